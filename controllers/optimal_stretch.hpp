// Optimal stretch controller of the interactive robot (controllers/README.md §3, eq. (2)).
//
// The hand displacement that opens the elbow fastest is along d = (p_h - p_s) / |p_h - p_s|.
// The controller is a CartesianImpedanceController whose translational stiffness pulls only
// along d and leaves the perpendicular plane compliant, so the person can move sideways:
//
//   K_trans = Gamma diag(k_x, 0, 0) Gamma^T = k_x d d^T
//   D_trans = 2 zeta sqrt(k_x) d d^T + d_perp (I - d d^T)      critical along d, light across
//   K_rot   = k_rot I,  D_rot = 2 zeta_rot sqrt(k_rot) I       the hand orientation is held
//
// Gamma convention. Here Gamma is the rotation with Gamma e_x = d (columns: d and two
// perpendicular unit vectors), so the global stiffness is Gamma K_local Gamma^T. The paper
// writes Gamma^T K_local Gamma with its Gamma the global-to-local map, i.e. our Gamma^T: the same
// matrix k_x d d^T. Since K_local's two free axes are equal (0) and share one damping, the
// roll of Gamma about d does not matter.
//
// Target (our choice). The target lies on the shoulder->hand ray, `stretch_distance` beyond
// the hand: with r = (p_h - p_s) . d,
//   x_d = p_s + min(r + stretch_distance, max_reach) d        (no cap when max_reach = 0).
// With p_h at the end effector this is a steady pull of k_x * stretch_distance along d that
// follows the hand; with max_reach = l_upper + l_fore the pull fades as the arm straightens
// instead of pulling on the straight arm. The perpendicular part of x - x_d meets zero
// stiffness, so only the distance along d matters. Before the first posture the target is the
// current end-effector position (no pull).
//
// Orientation target: set by setOrientationTarget()/holdCurrentOrientation(); otherwise the
// end-effector orientation of the first update() is latched and held.
//
// Degenerate posture. When |p_h - p_s| < min_arm_span, or a posture is not finite, the last
// valid direction is kept (initial_direction before any), so nothing becomes NaN.
//
// Frames: p_s, p_h and the state must all be in the interactive robot's base frame; the
// caller converts with the calibration (3)-(4).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/arm_model.hpp"
#include "controllers/cartesian_impedance.hpp"
#include "controllers/robot_state.hpp"

namespace armscye {

struct OptimalStretchConfig {
  double k_x = 200.0;                     ///< stiffness along d [N/m]
  double damping_ratio_along = 1.0;       ///< zeta: damping along d = 2 zeta sqrt(k_x) [Ns/m]
  double damping_perpendicular = 5.0;     ///< d_perp, light damping across d [Ns/m]
  double rotational_stiffness = 10.0;     ///< k_rot [Nm/rad] (libfranka example's value)
  double rotational_damping_ratio = 1.0;  ///< zeta_rot: D_rot = 2 zeta_rot sqrt(k_rot)
  double stretch_distance = 0.05;         ///< target beyond the hand along d [m] (>= 0)
  double max_reach = 0.0;                 ///< cap on |x_d - p_s| [m]; 0 = no cap
  double min_arm_span = 1e-4;             ///< below this |p_h - p_s| [m] d is kept
  Eigen::Vector3d initial_direction = Eigen::Vector3d::UnitX();  ///< d before any posture
  /// Nullspace, projector, torque and rate limits of the underlying impedance controller;
  /// its stiffness and damping are replaced by the stretch gains every tick.
  CartesianImpedanceConfig impedance{};
};

/// Throws std::invalid_argument naming the bad field.
void validate(const OptimalStretchConfig& config);

/// Gamma: a rotation with Gamma e_x = d (d unit). Exact for d = -e_x.
Eigen::Matrix3d stretchRotation(const Eigen::Vector3d& d);

/// K_global = Gamma diag(k_x, 0, 0) Gamma^T = k_x d d^T (eq. (2), d unit).
Eigen::Matrix3d stretchStiffness(const Eigen::Vector3d& d, double k_x);

struct StretchGains {
  Matrix6d stiffness = Matrix6d::Zero();
  Matrix6d damping = Matrix6d::Zero();
};

/// The 6x6 stiffness and damping of the header comment for a unit direction d.
StretchGains stretchGains(const OptimalStretchConfig& config, const Eigen::Vector3d& d);

/// x_d of the header comment for shoulder p_s, hand p_h and unit direction d.
Eigen::Vector3d stretchTarget(const OptimalStretchConfig& config, const Eigen::Vector3d& p_s,
                              const Eigen::Vector3d& p_h, const Eigen::Vector3d& d);

class OptimalStretchController {
 public:
  /// Validates `config` (throws std::invalid_argument).
  explicit OptimalStretchController(const OptimalStretchConfig& config = {});

  const OptimalStretchConfig& config() const { return config_; }

  /// Posture estimate for the next ticks, robot base frame [m]. Allocation-free, no throw.
  void setPosture(const Eigen::Vector3d& p_s, const Eigen::Vector3d& p_h);
  void setPosture(const ArmPosture& posture) { setPosture(posture.p_s, posture.p_h); }

  /// Orientation to hold (base frame; normalised here).
  void setOrientationTarget(const Eigen::Quaterniond& orientation);
  /// Holds the state's current end-effector orientation.
  void holdCurrentOrientation(const RobotState& state);

  /// The control callback: torque command without gravity. Allocation-free, no throw.
  Torques update(const RobotState& state, double dt);

  /// Unit stretch direction d in use.
  const Eigen::Vector3d& direction() const { return direction_; }
  /// True once a posture with |p_h - p_s| >= min_arm_span has been seen.
  bool hasDirection() const { return has_direction_; }
  /// Target pose of the most recent update().
  const CartesianTarget& target() const { return impedance_.target(); }
  const ImpedanceTerms& lastTerms() const { return impedance_.lastTerms(); }
  const CartesianImpedanceController& impedance() const { return impedance_; }

 private:
  OptimalStretchConfig config_;
  CartesianImpedanceController impedance_;
  Eigen::Vector3d p_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_h_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_ = Eigen::Vector3d::UnitX();
  Eigen::Quaterniond orientation_d_ = Eigen::Quaterniond::Identity();
  bool has_posture_ = false;
  bool has_direction_ = false;
  bool has_orientation_ = false;
};

}  // namespace armscye
