#include "engine/episode/lookahead_guard.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "engine/io/number_text.hpp"

namespace armscye {
namespace {

constexpr double kRolloutDt = 0.01;  // look-ahead and plan rollouts [s]

Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

}  // namespace

LookaheadGuard::LookaheadGuard(const Scenario& scenario, std::function<Eigen::Isometry3d()> W_T_EE)
    : W_T_B_(scenario.scene.W_T_B_D),
      radii_(scenario.scene.arm_body.radii),
      duration_s_(scenario.limits.duration_s),
      outcome_(scenario.outcome),
      W_T_EE_(std::move(W_T_EE)),
      gripper_(pandaGripperPrimitives(0.0)) {}

void LookaheadGuard::started(const DressingPolicy& policy, const PolicyInput& in) {
  // the full plan on the initial estimate, for the pictures
  std::unique_ptr<DressingPolicy> plan = policy.clone();
  PolicyInput x = in;
  x.dt = kRolloutDt;
  for (int i = 0; i < static_cast<int>(duration_s_ / kRolloutDt); ++i) {
    x.t += kRolloutDt;
    const PolicyOutput o = plan->step(x);
    W_planned_.push_back(W_T_B_ * o.x_target);
    if (o.converged)
      break;
  }
}

bool LookaheadGuard::approve(const DressingPolicy& policy, const PolicyInput& in) {
  if (!(outcome_.lookahead_s > 0.0))
    return true;
  if (t_last_check_ >= 0.0 && in.t - t_last_check_ < outcome_.lookahead_interval_s - 1e-12)
    return true;
  t_last_check_ = in.t;

  // roll a copy of the policy ahead on the current estimate
  std::unique_ptr<DressingPolicy> ahead = policy.clone();
  PolicyInput x = in;
  x.dt = kRolloutDt;
  const int n = std::max(1, static_cast<int>(std::lround(outcome_.lookahead_s / kRolloutDt)));
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(static_cast<std::size_t>(n) + 1);
  poses.push_back(W_T_EE_());
  W_lookahead_.clear();
  for (int i = 0; i < n; ++i) {
    x.t += kRolloutDt;
    const PolicyOutput o = ahead->step(x);
    if (!o.x_target.allFinite() || !o.q_target.coeffs().allFinite()) {
      veto_outcome_ = Outcome::physics_failure;
      veto_detail_ = "policy: non-finite target in the look-ahead";
      return false;
    }
    poses.push_back(W_T_B_ * pose(o.x_target, o.q_target));
    W_lookahead_.push_back(poses.back().translation());
    if (o.converged)
      break;
  }

  // FCL: the swept gripper against the estimated arm
  TrajectoryCheckConfig cc;
  cc.margin = outcome_.lookahead_margin_m;
  cc.waypoint_dt = kRolloutDt;
  const ArmPosture W_arm = transformPosture(W_T_B_, in.posture_estimate);
  const TrajectoryCheck check = checkTrajectory(W_arm, radii_, gripper_, poses, cc);
  if (!check.collides)
    return true;
  const std::string part(armPartName(check.at_contact.arm_part));
  veto_event_ = {in.t, "lookahead_veto",
                 "FCL: the planned path comes within " + fixedText(cc.margin, 3) +
                     " m of the estimated " + part + " in " + fixedText(check.time, 2) + " s",
                 check.time, "s"};
  veto_outcome_ = Outcome::collision;
  veto_detail_ = "look-ahead vetoed before execution: the path would touch the " + part;
  return false;
}

}  // namespace armscye
