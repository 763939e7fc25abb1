// A torque-controlled Franka Emika Panda simulated at the control rate (1 kHz by default).
//
// One tick, step(cmd, F_ext_W), does what the Franka firmware and the robot do:
//   1. tau_c     = rate_limit(cmd)           |tau_c - tau_J_d| <= dtau_max dt (1000 Nm/s)
//   2. tau_motor = clamp(tau_c + G_comp(q), +-tau_max)   firmware gravity compensation,
//                                                         then the joint torque limit
//      tau_J_d   = tau_motor - G_comp        (reported: the command actually applied)
//   3. tau_ext   = J^T [R_BW W_f; R_BW W_m]  external wrench at the TCP (world frame)
//   4. M(q) ddq  = tau_motor - G(q) - C(q, dq) dq + tau_ext - tau_friction
//      G_comp (the firmware's model) and G (the plant) are the same KDL model here, so they
//      cancel unless the motor torque saturates; they are kept apart so the structure is that
//      of the real robot.
//   5. symplectic Euler: dq+ = dq + dt ddq, q+ = q + dt dq+; joint friction (viscous plus
//      smoothed Coulomb, as an equivalent damping b(dq) >= 0) is taken implicitly,
//      (M + dt B) dq+ = M dq + dt (tau_motor - G - C dq + tau_ext), so stiff friction stays
//      stable at any dt.
//   6. joint position limits: q+ is clamped to [q_min, q_max] and the velocity into the limit
//      is zeroed (an inelastic stop).
//   7. M, C, G, J and O_T_EE are recomputed at the new (q, dq): readState() is then the state
//      a controller sees at the next tick.
// No exception and no allocation inside step(). A non-finite command, a non-finite result or a
// velocity beyond `blowup_velocity_factor` x dq_max sets failure() and freezes the state (every
// later step is ignored); the episode runner reports it as a physics failure.
//
// Deterministic: the same model, configuration and command sequence give bit-identical states.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "controllers/robot_state.hpp"
#include "engine/sim/panda_model.hpp"

namespace armscye {

/// Settings of one simulated Panda. Defaults: a Panda on a level base at the world origin.
struct PandaSimConfig {
  double dt = 1e-3;                                         ///< control/integration step [s]
  Eigen::Isometry3d W_T_B = Eigen::Isometry3d::Identity();  ///< robot base in the world
  Eigen::Vector3d W_g = Eigen::Vector3d(0.0, 0.0, -9.81);   ///< gravity, world frame [m/s^2]
  Vector7d q0 = pandaReadyPosture();                        ///< initial joint positions [rad]
  /// Viscous joint friction [Nm s/rad]: small, mainly numerical damping.
  Vector7d viscous_friction = Vector7d::Constant(0.02);
  /// Coulomb joint friction f [Nm], smoothed as f tanh(dq / coulomb_velocity). Default: the
  /// sigmoid friction identified by Gaz et al. 2019 (RA-L 4(4)), phi1/(1 + exp(-phi2 dq)),
  /// written symmetric about dq = 0: f = phi1 / 2, coulomb_velocity = 2 / phi2 (their offset
  /// phi3, a few hundredths of rad/s, is dropped so a robot at rest feels no friction torque).
  Vector7d coulomb_friction =
      (Vector7d() << 0.27308, 0.43612, 0.32034, 0.63970, 0.41952, 0.15151, 0.28245).finished();
  /// Smoothing velocity of the Coulomb term [rad/s], > 0 (2 / phi2 of Gaz et al.).
  Vector7d coulomb_velocity =
      (Vector7d() << 0.39077, 0.22061, 0.19732, 0.35776, 0.23961, 0.11673, 0.19350).finished();
  bool gravity_compensation = true;  ///< the firmware adds G(q) to the command (as on a Panda)
  bool limit_torque_rate = true;     ///< clamp the command's rate to the model's dtau_max
  /// |dq_i| > factor * dq_max_i is a blow-up (the real robot would stop far earlier).
  double blowup_velocity_factor = 10.0;
};

/// Why a simulated Panda stopped.
enum class PandaSimFailure {
  none,
  non_finite_command,  ///< a NaN/inf torque command or external wrench
  non_finite_state,    ///< the dynamics produced a NaN/inf
  velocity_blowup,     ///< a joint velocity exceeded blowup_velocity_factor * dq_max
};

/// Human-readable name of a failure ("none", "non_finite_command", ...).
const char* toString(PandaSimFailure failure);

/// One simulated Panda: the shared const model, its own KDL workspace and its state.
class PandaSim {
 public:
  /// Throws std::invalid_argument naming the bad field (dt <= 0, q0 outside the joint limits,
  /// negative friction, non-finite values, ...).
  explicit PandaSim(std::shared_ptr<const PandaModel> model, const PandaSimConfig& config = {});

  /// One control tick (see the header comment). `F_ext_W` = [force; moment] applied at the TCP,
  /// world frame [N, Nm]. Allocation-free, never throws.
  void step(const Torques& cmd, const Vector6d& F_ext_W = Vector6d::Zero());

  /// State at the current tick, libfranka-shaped (base frame), tau_J_d = the last applied
  /// command without gravity.
  const RobotState& readState() const { return state_; }
  /// TCP pose in the world frame, W_T_B * O_T_EE.
  Eigen::Isometry3d tcpPoseW() const;
  /// TCP twist [v; w] in the world frame (R_WB J dq) [m/s, rad/s].
  Vector6d tcpTwistW() const;
  /// World pose of model().linkNames()[frame] at the current q (for collision shapes).
  /// Non-const: it uses the robot's KDL workspace. Allocation-free.
  Eigen::Isometry3d linkPoseW(int frame);

  /// Resets the joint state and the command history (setup time; throws on q outside the
  /// limits or non-finite input). Clears a failure.
  void reset(const Vector7d& q, const Vector7d& dq = Vector7d::Zero());

  const Vector7d& q() const { return q_; }
  const Vector7d& dq() const { return dq_; }
  /// Total motor torque of the last tick, gravity compensation included [Nm].
  const Vector7d& motorTorque() const { return tau_motor_; }
  double time() const { return time_; }  ///< simulated time since the last reset [s]
  PandaSimFailure failure() const { return failure_; }
  bool failed() const { return failure_ != PandaSimFailure::none; }
  /// True when the last tick stopped a joint at a position limit.
  bool atJointLimit() const { return at_limit_; }

  const PandaModel& model() const { return *model_; }
  const PandaSimConfig& config() const { return config_; }

 private:
  void refreshState();

  std::shared_ptr<const PandaModel> model_;
  PandaSimConfig config_;
  PandaData data_;
  Eigen::Matrix3d R_BW_ = Eigen::Matrix3d::Identity();
  Vector7d q_ = Vector7d::Zero();
  Vector7d dq_ = Vector7d::Zero();
  Vector7d tau_cmd_ = Vector7d::Zero();    // last applied command, gravity excluded [Nm]
  Vector7d tau_motor_ = Vector7d::Zero();  // last total motor torque [Nm]
  RobotState state_;
  double time_ = 0.0;
  PandaSimFailure failure_ = PandaSimFailure::none;
  bool at_limit_ = false;
};

}  // namespace armscye
