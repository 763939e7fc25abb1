// One closed-loop dressing episode at 1 kHz, judged by the physics. The episode is the loop
// around four parts, each in its own file:
//   the scheme     DressingScheme (controllers/): estimator, optimal stretch, the dressing
//                  policy and both impedance controllers, one callback per tick;
//   the guard      LookaheadGuard: the policy's plan and FCL look-ahead, as the scheme's monitor;
//   the recorder   EpisodeRecorder: samples and metrics against the ground truth;
//   the judge      judge(): the outcome label from what the recorder measured.
//
// Each tick: sense both robots (the interactive robot's TCP, optionally with measurement noise,
// is all the estimator sees, besides the calibration and the known initial posture) -> the
// scheme -> actuate and advance the scene -> record (every sample_interval_s) -> judge. A
// physics failure of the scene, a look-ahead veto or a non-finite policy target ends the
// episode at once (physics_failure, collision, physics_failure).
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "controllers/dressing_policy.hpp"
#include "controllers/dressing_scheme.hpp"
#include "engine/episode/episode_recorder.hpp"
#include "engine/episode/episode_result.hpp"
#include "engine/episode/geometry_recorder.hpp"
#include "engine/episode/judge.hpp"
#include "engine/episode/lookahead_guard.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace armscye {

/// A running episode; step() until done(). Construction throws SetupError for a scene that
/// cannot be built (openEpisode, open_episode.hpp, adds which scenario); stepping never throws.
class Episode {
 public:
  /// `geometry`: whether to keep the cloth and skeleton geometry per sample (off by default).
  Episode(const Scenario& scenario, std::unique_ptr<DressingPolicy> policy,
          const GeometryConfig& geometry = {});
  ~Episode();
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  /// One control tick. Returns false once the episode has a label.
  bool step();
  bool done() const { return result_.outcome != Outcome::running; }
  /// Runs to the end.
  const EpisodeResult& run();

  const DressingScene& scene() const { return *scene_; }
  const Scenario& scenario() const { return scenario_; }
  const EpisodeResult& result() const { return result_; }
  /// Cloth nodes and skeleton per sample (empty unless enabled at construction).
  const EpisodeGeometry& geometry() const { return geometry_.geometry(); }
  /// Latest estimate in the world frame.
  ArmPosture estimateWorld() const;
  /// The current look-ahead path (world), empty before dressing starts.
  const std::vector<Eigen::Vector3d>& lookahead() const { return guard_->lookahead(); }
  /// Progress-curve transition points on the initial posture: s at the arc's ends.
  double sElbowBegin() const { return arc0_.s_begin; }
  double sElbowEnd() const { return arc0_.s_end; }

 private:
  // The tick's parts; each returns false once the episode has a label.
  bool control();    ///< sense -> DressingScheme::update; a veto or bad target ends it
  bool actuate();    ///< the scene steps with the scheme's torques
  bool judgeTick();  ///< grasp, sample when due, judge()
  void record(bool last = false);
  void event(const std::string& type, const std::string& detail, double value = 0.0,
             const std::string& unit = "");
  void finish(Outcome outcome, const std::string& detail);

  Scenario scenario_;
  std::unique_ptr<DressingScene> scene_;
  std::unique_ptr<DressingScheme> scheme_;
  std::unique_ptr<LookaheadGuard> guard_;
  EpisodeRecorder recorder_;
  GeometryRecorder geometry_;
  JudgeState judge_;
  EpisodeResult result_;
  std::mt19937_64 rng_;
  SchemeCommand last_cmd_;
  bool converged_ = false;
  double t_converged_ = 0.0;
  double t_dressing_start_ = 0.0;
  int grasped0_ = 0;
  std::size_t slips_seen_ = 0;
  ElbowArcProgress arc0_;
  double wall_start_ = 0.0;
};

}  // namespace armscye
