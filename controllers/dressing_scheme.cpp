#include "controllers/dressing_scheme.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace armscye {

DressingScheme::DressingScheme(const DressingSchemeConfig& config, const ArmPosture& initial_D,
                               const RobotState& state_I, const RobotState& state_D,
                               std::unique_ptr<DressingPolicy> policy)
    : config_(config), bimanual_(config.bimanual, initial_D, state_I), policy_(std::move(policy)) {
  if (!policy_)
    throw std::invalid_argument("DressingScheme: no policy");
  if (!(config_.force_limit_N >= 0.0) || !std::isfinite(config_.force_limit_N))
    throw std::invalid_argument("DressingScheme: force_limit_N must be finite and >= 0");
  const CoordinationGate& g = config_.gate;
  if (!(g.psi_open_deg >= 0.0 && g.psi_open_deg <= 180.0) || !(g.margin_m >= 0.0) ||
      !(g.settle_rate_deg_s > 0.0) || !(g.settle_s >= 0.0) || !(g.timeout_s >= 0.0) ||
      !std::isfinite(g.margin_m + g.settle_rate_deg_s + g.settle_s + g.timeout_s))
    throw std::invalid_argument(
        "DressingScheme: gate: psi_open_deg in [0, 180], margin_m, settle_s, timeout_s >= 0 "
        "and settle_rate_deg_s > 0 expected (all finite)");
  gate_open_ = g.psi_open_deg == 0.0;
  const CartesianTarget start = toCartesianTarget(state_D);
  bimanual_.setDressingTarget(start);
  target_.x_target = start.position;
  target_.q_target = start.orientation;
}

SchemeCommand DressingScheme::update(const RobotState& state_I, const RobotState& state_D, double t,
                                     double dt, const ArmPosture* measured_posture_D) {
  // 1. estimator, stretch and D's impedance towards the previous tick's target
  const BimanualCommand b = bimanual_.update(state_I, state_D, dt);
  SchemeCommand cmd;
  cmd.tau_I = b.tau_I;
  cmd.tau_D = b.tau_D;
  cmd.estimate = b.estimate;
  cmd.psi_estimate = b.psi_estimate;
  cmd.gripper = b.gripper;
  cmd.halt = halt_;
  if (halt_ != SchemeHalt::none) {
    cmd.dressing = dressing_;
    cmd.target = target_;
    return cmd;
  }

  // 2. the policy's input: the posture and D's gripper pose, D's base frame
  PolicyInput in;
  in.posture_estimate = measured_posture_D ? *measured_posture_D : b.estimate;
  in.t = t;
  in.dt = dt;
  const Eigen::Map<const Eigen::Matrix4d> O_T_EE(state_D.O_T_EE.data());
  in.x_gripper = O_T_EE.block<3, 1>(0, 3);
  in.q_gripper = Eigen::Quaterniond(O_T_EE.block<3, 3>(0, 0)).normalized();

  // 3. start once the robots have settled
  if (!dressing_ && t + 1e-12 >= config_.start_delay_s) {
    policy_->reset(in);
    dressing_ = true;
    cmd.started_now = true;
    if (monitor_)
      monitor_->started(*policy_, in);
  }
  cmd.dressing = dressing_;
  if (!dressing_) {
    cmd.target = target_;
    return cmd;
  }

  // The force limit: D's own estimate of the cloth's pull, as on the real robot.
  const Eigen::Map<const Eigen::Vector3d> O_f_ext(state_D.O_F_ext_hat_K.data());
  const double f_ext = O_f_ext.norm();
  cmd.force_limited = config_.force_limit_N > 0.0 && f_ext > config_.force_limit_N;
  cmd.gated = gateHolds(b, dt, cmd);
  if (cmd.force_limited || cmd.gated) {
    // Hold the progress (dt 0 for the progress dynamics, a stopped clock for a time-driven
    // policy); the target still follows the estimated arm.
    held_s_ += dt;
    in.dt = 0.0;
  }
  in.t = t - held_s_;

  // 4. one policy step, if the monitor lets it; its target is D's from the next tick
  if (monitor_ && !monitor_->approve(*policy_, in)) {
    halt_ = cmd.halt = SchemeHalt::vetoed;
    cmd.target = target_;
    return cmd;
  }
  PolicyOutput out = policy_->step(in);
  if (!out.x_target.allFinite() || !out.q_target.coeffs().allFinite()) {
    halt_ = cmd.halt = SchemeHalt::non_finite_target;
    cmd.target = target_;
    return cmd;
  }
  target_ = out;
  if (cmd.force_limited) {
    // Give way along the pull by the excess: the spring then pulls with about the limit.
    const double k = config_.bimanual.dressing.stiffness(0, 0);
    if (k > 0.0)
      out.x_target += O_f_ext / f_ext * (f_ext - config_.force_limit_N) / k;
  }
  bimanual_.setDressingTarget({out.x_target, out.q_target});
  if (out.converged && !converged_) {
    converged_ = true;
    cmd.converged_now = true;
  }
  cmd.target = target_;
  return cmd;
}

bool DressingScheme::gateHolds(const BimanualCommand& b, double dt, SchemeCommand& cmd) {
  if (gate_open_)
    return false;
  const CoordinationGate& g = config_.gate;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  // The stretch has settled when the estimated psi has been steady for settle_s.
  const double rate = dt > 0.0 ? std::abs(b.psi_estimate - psi_prev_) / dt : 0.0;
  psi_settled_s_ = rate < g.settle_rate_deg_s * kDeg ? psi_settled_s_ + dt : 0.0;
  psi_prev_ = b.psi_estimate;
  const ElbowArcProgress arc = elbowArcProgress(bimanual_.dressingFrame());
  const double length = bimanual_.dressingFrame().length;
  const double s_gate = arc.s_begin - (length > 0.0 ? g.margin_m / length : 0.0);
  if (b.gripper.s < s_gate)
    return false;  // not at the gate yet
  GateOpened why = GateOpened::not_yet;
  if (b.psi_estimate >= g.psi_open_deg * kDeg)
    why = GateOpened::psi_reached;
  else if (psi_settled_s_ >= g.settle_s)
    why = GateOpened::stretch_settled;
  else if (gate_wait_s_ >= g.timeout_s)
    why = GateOpened::timeout;
  if (why != GateOpened::not_yet) {
    gate_open_ = true;
    cmd.gate_opened_now = why;
    cmd.gate_wait_s = gate_wait_s_;
    return false;
  }
  gate_wait_s_ += dt;
  cmd.gate_wait_s = gate_wait_s_;
  return true;
}

}  // namespace armscye
