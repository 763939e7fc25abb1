// The whole bimanual dressing scheme as one control callback, the way a dual-arm libfranka loop
// would call it: update(state_I, state_D, t) -> {tau_I, tau_D, diagnostics}.
//
// Each tick, in this order:
//   1. BimanualController: the posture estimate from I's end effector alone, the optimal
//      stretch (or a pose hold) on I, D's impedance towards the target of the previous tick;
//   2. from start_delay_s on, the dressing policy: reset() once on the first tick, then one
//      step() per tick on the estimated posture (or a measured one, when the caller gives it);
//      its target becomes D's impedance target for the next tick.
// A PolicyMonitor (e.g. a collision look-ahead) sees the policy before each step and may veto
// it: the scheme then halts, D keeps its last target, and the policy is not stepped again. A
// non-finite policy target halts it the same way. Allocation free after construction, except
// in what a monitor does.
#pragma once

#include <memory>

#include "controllers/bimanual_controller.hpp"
#include "controllers/dressing_policy.hpp"

namespace armscye {

/// Explicit coordination (beyond the paper, whose robots coordinate only implicitly): D waits
/// before the elbow until I has opened it, judged only from what the robots know (the estimated
/// elbow angle and D's gripper in the estimated dressing coordinate). D holds its progress (as
/// under the force limit) from the gate on until the estimated psi reaches psi_open_deg, or the
/// stretch has settled (the estimated psi changing by less than settle_rate_deg_s for settle_s),
/// or timeout_s has passed (the fallback: D goes on as without the gate). It opens once.
struct CoordinationGate {
  double psi_open_deg = 0.0;       ///< the boundary elbow angle psi* [deg]; 0 = no gate
  double margin_m = 0.05;          ///< the gate stands this far before the elbow arc [m]
  double settle_rate_deg_s = 2.0;  ///< a slower estimated psi counts as settled [deg/s]
  double settle_s = 0.5;           ///< for this long [s]
  double timeout_s = 5.0;          ///< longest wait at the gate [s]
};

enum class GateOpened { not_yet, psi_reached, stretch_settled, timeout };

struct DressingSchemeConfig {
  BimanualConfig bimanual{};
  double start_delay_s = 0.3;  ///< the robots settle (and I stretches) before D moves [s]
  /// Force limit on the dressing robot [N], on its own estimate of the external force
  /// (RobotState::O_F_ext_hat_K of D, as libfranka reports it); 0 = none. Above it the policy
  /// holds its progress (it is stepped with dt = 0, so it still follows the estimated arm) and
  /// D's target gives way along the pull by the excess over the translational stiffness, so the
  /// impedance pulls with about the limit; at or below it the policy advances again. A sleeve
  /// that stays stuck keeps D at the limit until the episode's time runs out.
  double force_limit_N = 0.0;
  CoordinationGate gate{};
};

/// Sees the dressing policy at the start of the motion and before each of its steps.
class PolicyMonitor {
 public:
  virtual ~PolicyMonitor() = default;
  /// Once, after the policy's reset() and before its first step().
  virtual void started(const DressingPolicy& /*policy*/, const PolicyInput& /*in*/) {}
  /// Before each step(); false vetoes it and halts the scheme.
  virtual bool approve(const DressingPolicy& /*policy*/, const PolicyInput& /*in*/) { return true; }
};

enum class SchemeHalt { none, vetoed, non_finite_target };

/// One tick's command and what the scheme knows.
struct SchemeCommand {
  Torques tau_I;               ///< interactive robot, gravity excluded [Nm]
  Torques tau_D;               ///< dressing robot, gravity excluded [Nm]
  ArmPosture estimate;         ///< estimated posture, D's base frame [m]
  double psi_estimate = 0.0;   ///< estimated elbow angle [rad]
  DressingCoordinate gripper;  ///< D's gripper in the estimated dressing coordinate
  PolicyOutput target;         ///< D's current target, D's base frame (the start pose at first)
  bool dressing = false;       ///< the policy has started
  bool started_now = false;    ///< it started in this tick
  bool converged_now = false;  ///< it reported convergence for the first time in this tick
  bool force_limited = false;  ///< the force limit held the policy in this tick
  bool gated = false;          ///< the coordination gate held the policy in this tick
  /// Why the gate opened, set in the tick it did (not_yet otherwise), and how long D waited.
  GateOpened gate_opened_now = GateOpened::not_yet;
  double gate_wait_s = 0.0;
  SchemeHalt halt = SchemeHalt::none;  ///< set in the tick that halted the scheme, and after
};

class DressingScheme {
 public:
  /// `initial_D`: the known starting posture in D's base frame; the robots' first states. Throws
  /// on a degenerate posture or no policy.
  DressingScheme(const DressingSchemeConfig& config, const ArmPosture& initial_D,
                 const RobotState& state_I, const RobotState& state_D,
                 std::unique_ptr<DressingPolicy> policy);

  /// One control tick at time t [s] with period dt [s]. `measured_posture_D`, when given,
  /// replaces the estimate as the policy's input (motion capture; the ablation's ground truth).
  SchemeCommand update(const RobotState& state_I, const RobotState& state_D, double t, double dt,
                       const ArmPosture* measured_posture_D = nullptr);

  /// Not owned; may be null. Set before the first update.
  void setMonitor(PolicyMonitor* monitor) { monitor_ = monitor; }

  const DressingPolicy& policy() const { return *policy_; }
  const BimanualController& bimanual() const { return bimanual_; }
  const DressingSchemeConfig& config() const { return config_; }

 private:
  // The coordination gate's decision for this tick (true: hold); updates its state.
  bool gateHolds(const BimanualCommand& b, double dt, SchemeCommand& cmd);

  DressingSchemeConfig config_;
  BimanualController bimanual_;
  std::unique_ptr<DressingPolicy> policy_;
  PolicyMonitor* monitor_ = nullptr;
  PolicyOutput target_;
  bool dressing_ = false;
  bool converged_ = false;
  double held_s_ = 0.0;  ///< time the force limit or the gate held the policy [s]
  bool gate_open_ = false;
  double gate_wait_s_ = 0.0;
  double psi_settled_s_ = 0.0;  ///< how long the estimated psi has been steady [s]
  double psi_prev_ = 0.0;
  SchemeHalt halt_ = SchemeHalt::none;
};

}  // namespace armscye
