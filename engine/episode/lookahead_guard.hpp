// The look-ahead guard of an episode: a PolicyMonitor of the dressing scheme. At the start it
// rolls a copy of the policy over the whole motion on the initial estimate (the planned path of
// the pictures). Every lookahead_interval_s it rolls a copy lookahead_s ahead on the current
// estimate and FCL checks that path continuously against the estimated arm; a path that would
// come within lookahead_margin_m is vetoed before execution.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/dressing_scheme.hpp"
#include "engine/episode/episode_result.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/sim/collision.hpp"

namespace armscye {

class LookaheadGuard final : public PolicyMonitor {
 public:
  /// `W_T_EE` reads D's TCP pose in the world at the time of a check.
  LookaheadGuard(const Scenario& scenario, std::function<Eigen::Isometry3d()> W_T_EE);

  void started(const DressingPolicy& policy, const PolicyInput& in) override;
  bool approve(const DressingPolicy& policy, const PolicyInput& in) override;

  /// The whole plan on the initial estimate (world) [m].
  const std::vector<Eigen::Vector3d>& planned() const { return W_planned_; }
  /// The latest look-ahead path (world) [m]; empty before dressing starts.
  const std::vector<Eigen::Vector3d>& lookahead() const { return W_lookahead_; }

  /// Why the guard vetoed, once it has: the outcome (collision, or physics_failure for a
  /// non-finite look-ahead), its detail and the veto event (type empty for none).
  Outcome vetoOutcome() const { return veto_outcome_; }
  const std::string& vetoDetail() const { return veto_detail_; }
  const EpisodeEvent& vetoEvent() const { return veto_event_; }

 private:
  Eigen::Isometry3d W_T_B_;
  ArmRadii radii_;
  double duration_s_ = 0.0;
  OutcomeConfig outcome_;
  std::function<Eigen::Isometry3d()> W_T_EE_;
  std::vector<Primitive> gripper_;
  double t_last_check_ = -1.0;
  std::vector<Eigen::Vector3d> W_planned_;
  std::vector<Eigen::Vector3d> W_lookahead_;
  Outcome veto_outcome_ = Outcome::running;
  std::string veto_detail_;
  EpisodeEvent veto_event_;
};

}  // namespace armscye
