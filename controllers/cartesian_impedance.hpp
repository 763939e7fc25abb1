// Hardware-agnostic Cartesian impedance controller for a Franka Panda (controllers/README.md §3).
//
// It reproduces libfranka's cartesian_impedance_control example (and the franka_ros
// cartesian_impedance_example_controller) as a pure callback from a RobotState to a torque
// command, so the same object runs in the twin and inside franka::Robot::control():
//
//   e        = [x - x_d; e_rot]                                   pose error, base frame
//   e_rot    = -R * (q^-1 * q_d).vec(),  q_d sign-flipped when q . q_d < 0
//   F        = -K e - D (J dq)                                    task wrench [N, Nm]
//   tau_task = J^T F
//   tau_ns   = (I - J^T J^T#) (k_ns (q_d_ns - q) - 2 sqrt(k_ns) dq)
//   tau      = tau_task + tau_ns + coriolis                       (no gravity: firmware adds it)
//   tau      = clamp(tau, -tau_max, tau_max)                      (optional torque limits)
//   tau      = tau_J_d + clamp(tau - tau_J_d, -rate dt, rate dt)  (torque-rate saturation)
//
// Orientation error. Exactly libfranka's: the vector part of the error quaternion, i.e.
// sin(theta/2) * axis for a rotation of theta about axis (base frame), not theta * axis. A
// rotational stiffness k therefore acts as k/2 for small angles, as on the real example.
// Sign: the current frame rotated by +theta about a (base frame) from the target gives
// e_rot = +sin(theta/2) a, so -K e_rot turns it back, like x - x_d for position.
//
// Nullspace projector. J^T# is a generalised inverse of J^T, chosen by `NullspaceProjector`:
//   kDynamicallyConsistent (default)  J^T# = Lambda J M^-1, Lambda = (J M^-1 J^T + lambda^2 I)^-1
//       (Khatib). Then J M^-1 tau_ns = 0: the posture torque causes no end-effector
//       acceleration. Uses state.mass; if the mass matrix is not positive definite (e.g. a
//       simulator that leaves it zero) the tick falls back to kPseudoInverse.
//   kPseudoInverse  J^T# = (J J^T + lambda^2 I)^-1 J, the damped pseudo-inverse of J^T used by
//       the libfranka/franka_ros examples. Then J tau_ns = 0: tau_ns is orthogonal to every
//       J^T F, so it maps to no end-effector wrench.
// lambda (`singular_damping`) keeps both finite at singular configurations; with lambda = 0 the
// properties above are exact, with the default they hold to ~lambda^2 / sigma_min^2.
//
// Damping. "Critical" damping follows libfranka's convention D = 2 sqrt(K) (unit Cartesian
// inertia); criticalDamping() takes the symmetric matrix square root, so a rank-one K = k d d^T
// gets D = 2 sqrt(k) d d^T.
//
// Real-time contract. update() allocates nothing, throws nothing and uses fixed-size Eigen
// types on Eigen::Map views of the state's column-major std::arrays. Configuration is checked
// (and may throw) only in the constructor and setConfig().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "controllers/panda_types.hpp"
#include "controllers/robot_state.hpp"

namespace armscye {

/// Block-diagonal stiffness diag(k_trans I3, k_rot I3) [N/m, Nm/rad].
Matrix6d diagonalStiffness(double k_trans, double k_rot);

/// libfranka's critical damping D = 2 sqrt(K): the symmetric positive semi-definite square
/// root of K (K must be symmetric PSD). Exact 2 sqrt(K_ii) for a diagonal K.
Matrix6d criticalDamping(const Matrix6d& stiffness);

enum class NullspaceProjector {
  dynamically_consistent,  ///< J^T# = Lambda J M^-1 (uses RobotState::mass)
  pseudo_inverse,          ///< J^T# = pinv(J^T), as libfranka's example
};

/// Gains and limits. All defaults are libfranka's cartesian_impedance_control example unless
/// stated. Matrices act on [translation; rotation] in the robot base frame.
struct CartesianImpedanceConfig {
  /// K, symmetric PSD [N/m | N/rad; Nm/m | Nm/rad]. Default diag(150 I3, 10 I3).
  Matrix6d stiffness = diagonalStiffness(150.0, 10.0);
  /// D, symmetric PSD [Ns/m | Ns/rad; ...]. Default 2 sqrt(K) = diag(24.49 I3, 6.32 I3).
  Matrix6d damping = criticalDamping(diagonalStiffness(150.0, 10.0));
  /// k_ns [Nm/rad], joint-space posture stiffness inside the nullspace (franka_ros default
  /// 0.5); its damping is 2 sqrt(k_ns). 0 disables the nullspace term.
  double nullspace_stiffness = 0.5;
  /// q_d_ns [rad], nullspace posture target. Default: Panda ready posture.
  Vector7d q_d_nullspace = pandaReadyPosture();
  NullspaceProjector projector = NullspaceProjector::dynamically_consistent;
  /// lambda in the damped inverses of the projector (dimension of the Jacobian's singular
  /// values). 0 = undamped.
  double singular_damping = 1e-3;
  /// Torque-rate limit [Nm/s]: |tau - tau_J_d| <= max_torque_rate * dt. 1000 Nm/s = 1 Nm per
  /// 1 ms tick (libfranka's delta_tau_max = 1.0). +infinity disables.
  double max_torque_rate = 1000.0;
  /// Clamp |tau_i| <= torque_limits_i before the rate limit.
  bool limit_torque = true;
  Vector7d torque_limits = pandaTorqueLimits();  ///< [Nm], > 0
};

/// Throws std::invalid_argument naming the bad field (non-finite, K or D not symmetric PSD,
/// negative stiffness/damping/rate, non-positive torque limit).
void validate(const CartesianImpedanceConfig& config);

/// Desired end-effector pose in the robot base frame.
struct CartesianTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               ///< x_d [m], base frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< q_d, base frame
};

/// Pose error [x - x_d; e_rot] (see the header comment) of the end effector at (position,
/// orientation) with respect to the target. `orientation` and `target.orientation` must be
/// unit quaternions.
Vector6d poseError(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
                   const CartesianTarget& target);

/// Pose error of the state's end effector (O_T_EE) with respect to the target.
Vector6d poseError(const RobotState& state, const CartesianTarget& target);

/// Every term of one tick, for tests and logging.
struct ImpedanceTerms {
  Vector6d error = Vector6d::Zero();            ///< e = [x - x_d; e_rot] [m, -]
  Vector6d wrench = Vector6d::Zero();           ///< F = -K e - D J dq [N, Nm], base frame
  Vector7d tau_task = Vector7d::Zero();         ///< J^T F [Nm]
  Vector7d tau_nullspace = Vector7d::Zero();    ///< projected posture torque [Nm]
  Vector7d tau_coriolis = Vector7d::Zero();     ///< C(q, dq) dq [Nm]
  Vector7d tau_unsaturated = Vector7d::Zero();  ///< sum of the three, before any limit [Nm]
  Vector7d tau_command = Vector7d::Zero();      ///< after torque and rate limits [Nm]
  /// Projector actually used (kPseudoInverse after a mass-matrix fallback).
  NullspaceProjector projector_used = NullspaceProjector::dynamically_consistent;
  /// False when a term was not finite; the command then repeats state.tau_J_d.
  bool finite = true;
};

/// One tick as a free function: all terms, limits and rate saturation. `dt` [s] is the time
/// since the previous command (libfranka's period); dt <= 0 or non-finite allows no change
/// (tau = tau_J_d). Allocation-free.
ImpedanceTerms computeImpedance(const CartesianImpedanceConfig& config,
                                const CartesianTarget& target, const RobotState& state, double dt);

/// Rate saturation alone: tau_J_d + clamp(tau - tau_J_d, +-max_torque_rate * dt).
Vector7d saturateTorqueRate(const Vector7d& tau, const Vector7d& tau_J_d, double max_torque_rate,
                            double dt);

/// Holds a configuration and a target; update() is the control callback body.
///
///   CartesianImpedanceController ctrl(config);
///   ctrl.setTarget(toCartesianTarget(initial_state));
///   robot.control([&](const franka::RobotState& s, franka::Duration p) {
///     return toFranka(ctrl.update(fromFranka(s, model), p.toSec()));
///   });
class CartesianImpedanceController {
 public:
  /// Validates `config` (throws std::invalid_argument).
  explicit CartesianImpedanceController(const CartesianImpedanceConfig& config = {});

  /// Replaces the whole configuration (validated, may throw: not for the control tick).
  void setConfig(const CartesianImpedanceConfig& config);
  const CartesianImpedanceConfig& config() const { return config_; }

  /// Target pose; the orientation is normalised here. Allocation-free.
  void setTarget(const CartesianTarget& target);
  void setTarget(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);
  const CartesianTarget& target() const { return target_; }

  /// Replaces K and D for the next ticks (e.g. a direction-dependent stiffness). Not
  /// validated: the caller keeps them symmetric PSD. Allocation-free.
  void setStiffness(const Matrix6d& stiffness, const Matrix6d& damping);
  void setNullspaceTarget(const Vector7d& q_d_nullspace);

  /// The control callback: torque command without gravity. Allocation-free, no throw;
  /// deterministic given (state, dt, config, target). Records the terms in lastTerms().
  Torques update(const RobotState& state, double dt);

  /// Terms of the most recent update().
  const ImpedanceTerms& lastTerms() const { return last_; }

 private:
  CartesianImpedanceConfig config_;
  CartesianTarget target_;
  ImpedanceTerms last_;
};

/// The state's current end-effector pose as a target (hold still).
CartesianTarget toCartesianTarget(const RobotState& state);

}  // namespace armscye
