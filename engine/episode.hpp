// One closed-loop dressing episode at 1 kHz (method.md section 1), judged by the physics.
//
// Each tick: sense both robots (the interactive robot's TCP, optionally with measurement noise,
// is all the estimator sees, besides the calibration and the known initial posture) ->
// BimanualController (estimator, optimal stretch on I, impedance on D) -> the scene steps. From
// start_delay_s on, the dressing policy turns the *estimated* posture (or the ground truth, for
// the ablation) into D's next target. Every lookahead_interval_s a copy of the policy is rolled
// lookahead_s ahead on the current estimate and FCL checks that path continuously against the
// estimated arm; a path that would come within lookahead_margin_m is vetoed before execution.
//
// Measures (ground truth, world frame), sampled every sample_interval_s:
//   ring progress  s of the armscye ring's centroid on the true posture's progress curve, and
//                  of its least-advanced node;
//   winding        the ring's winding number about the upper-arm axis (the signed angle swept by
//                  the ring's nodes projected on the plane normal to p_e -> p_s, over 2 pi);
//   estimator      |p_e_hat - p_e|; psi true and estimated;
//   forces         the grasp's filtered pull, the low-passed cloth-on-arm estimate (ClothWorld);
//   clearance      FCL signed distance from the gripper to the true arm.
//
// Outcome labels (first that applies ends the episode):
//   physics_failure  the scene failed (NaN, runaway speed, the hand torn from the soft hand);
//   collision        FCL vetoed the look-ahead, or the executed gripper went deeper than
//                    collision_depth_m into the true arm;
//   slip             the gripper lost slip_fraction of the nodes it grasped;
//   success          the armscye encircles the upper arm at the shoulder, held for
//                    success_hold_s: |winding| >= min_winding, every ring node past the elbow arc
//                    (s_ring_min >= the arc's end) and the ring's leading node at
//                    s_ring_max >= success_progress. (The gripper holds the ring's top, so the
//                    centroid trails the leading node by about the ring's radius.)
//   stuck_at_elbow   the ring made no progress (< stall_progress) for stall_time_s while the
//                    gripper led it, with the ring centroid at the elbow (between the elbow arc's
//                    ends, +- elbow_margin) — or the same position when the policy had converged
//                    and settle_s passed;
//   stopped_short    the policy converged, settle_s passed, and none of the above;
//   timeout          duration_s reached first.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "controllers/bimanual_controller.hpp"
#include "controllers/dressing_policy.hpp"
#include "engine/collision.hpp"
#include "engine/dressing_scene.hpp"
#include "engine/scenario.hpp"

namespace armscye {

enum class Outcome {
  running,
  success,
  stuck_at_elbow,
  slip,
  collision,
  stopped_short,
  timeout,
  physics_failure
};
std::string outcomeName(Outcome outcome);

struct EpisodeEvent {
  double t = 0.0;      ///< [s]
  std::string type;    ///< dressing_start, elbow_passage, slip, lookahead_veto, ...
  std::string detail;  ///< human-readable
  double value = 0.0;  ///< the event's number (force, distance, ...), 0 if none
};

struct EpisodeSample {
  double t = 0.0;                ///< [s]
  double s_policy = 0.0;         ///< the policy's progress / phase [-]
  double s_ring = 0.0;           ///< ring-centroid progress [-]
  double s_ring_min = 0.0;       ///< least-advanced ring node [-]
  double s_ring_max = 0.0;       ///< most-advanced ring node [-]
  double winding = 0.0;          ///< ring winding number about the upper arm [-]
  double psi = 0.0;              ///< true elbow angle [rad]
  double psi_estimate = 0.0;     ///< estimated elbow angle [rad]
  double estimator_error = 0.0;  ///< |p_e_hat - p_e| [m]
  double pull = 0.0;             ///< filtered |pull| on the gripper [N]
  double force_on_arm = 0.0;     ///< low-passed |cloth-on-arm| estimate [N]
  double clearance = 0.0;        ///< gripper to the true arm [m]
  int grasped_nodes = 0;
  int contact_nodes = 0;
  Eigen::Vector3d W_p_gripper = Eigen::Vector3d::Zero();  ///< D's TCP [m]
  Eigen::Vector3d W_p_target = Eigen::Vector3d::Zero();   ///< policy target [m]
  Eigen::Vector3d W_p_elbow_estimate = Eigen::Vector3d::Zero();
  Eigen::Vector3d W_p_elbow = Eigen::Vector3d::Zero();
};

struct EpisodeMetrics {
  double progress_final = 0.0;      ///< ring centroid [-]
  double progress_min_final = 0.0;  ///< least-advanced ring node [-]
  double progress_max = 0.0;        ///< best ring-centroid progress reached [-]
  double winding_final = 0.0;
  double psi_initial_deg = 0.0;
  double psi_final_deg = 0.0;
  double psi_at_elbow_passage_deg = -1.0;  ///< -1: no passage
  double estimator_error_max_m = 0.0;
  double estimator_error_avg_m = 0.0;
  double peak_pull_N = 0.0;
  double peak_force_on_arm_N = 0.0;
  double min_clearance_m = 0.0;
  double path_length_m = 0.0;  ///< executed gripper path
  double policy_progress_final = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  long long cloth_steps = 0;
};

struct EpisodeResult {
  Outcome outcome = Outcome::running;
  std::string detail;  ///< why the label was given
  std::vector<EpisodeEvent> events;
  std::vector<EpisodeSample> samples;
  std::vector<Eigen::Vector3d> W_planned;  ///< the policy's full plan on the initial estimate
  EpisodeMetrics metrics;
  std::uint64_t state_hash = 0;  ///< DressingScene::stateHash at the end
};

/// Progress, least progress and winding of a ring of points around a posture (world frame).
struct RingProgress {
  double s_centroid = 0.0;
  double s_min = 0.0;
  double s_max = 0.0;
  double winding = 0.0;
};
RingProgress ringProgress(const DressingFrame& frame, const std::vector<Eigen::Vector3d>& nodes,
                          const std::vector<int>& ring);

/// Winding number of a closed polyline about the line through `origin` along unit `axis`.
double windingNumber(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis);

/// A running episode; step() until done(). Construction throws (bad scenario or placement);
/// stepping never does.
class Episode {
 public:
  Episode(const Scenario& scenario, std::unique_ptr<DressingPolicy> policy);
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
  /// Latest estimate in the world frame.
  ArmPosture estimateWorld() const;
  /// The current look-ahead path (world), empty before dressing starts.
  const std::vector<Eigen::Vector3d>& lookahead() const { return lookahead_W_; }
  /// Progress-curve transition points on the initial posture: s at the arc's ends.
  double sElbowBegin() const { return s_he_; }
  double sElbowEnd() const { return s_es_; }

 private:
  void sample();
  void event(const std::string& type, const std::string& detail, double value = 0.0);
  void finish(Outcome outcome, const std::string& detail);
  bool vetLookahead(const PolicyInput& in);
  PolicyInput policyInput(const BimanualCommand& cmd) const;

  Scenario scenario_;
  std::unique_ptr<DressingScene> scene_;
  std::unique_ptr<BimanualController> controller_;
  std::unique_ptr<DressingPolicy> policy_;
  std::vector<Primitive> gripper_;
  EpisodeResult result_;
  std::mt19937_64 rng_;
  BimanualCommand last_cmd_;
  PolicyOutput last_out_;
  std::vector<Eigen::Vector3d> lookahead_W_;
  bool dressing_ = false;
  bool converged_ = false;
  double t_converged_ = 0.0;
  double t_last_sample_ = -1.0;
  DressingFrame sample_frame_;  ///< true-posture frame of the last sample (built once per sample)
  double t_last_vet_ = -1.0;
  double best_s_ring_ = -1e9;
  double t_best_s_ring_ = 0.0;
  double t_success_since_ = -1.0;
  bool elbow_passed_ = false;
  int grasped0_ = 0;
  std::size_t slips_seen_ = 0;
  double s_he_ = 0.0;
  double s_es_ = 0.0;
  double error_sum_ = 0.0;
  long long error_n_ = 0;
  double wall_start_ = 0.0;
  Eigen::Vector3d W_p_gripper_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_arm_lp_ = Eigen::Vector3d::Zero();
};

}  // namespace armscye
