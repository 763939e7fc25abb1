// One 1 kHz tick of the bimanual scheme (controllers/README.md §7): the posture estimator (from the
// interactive robot's end effector only), the optimal stretch controller on the interactive
// robot I, the dressing coordinate of the dressing robot's gripper, and the Cartesian impedance
// controller on the dressing robot D. The dressing policy sets D's target between ticks.
// Frames: the estimate lives in D's base frame (calibration (3)-(4): x^D = D_T_I x^I).
// Allocation free and exception free after construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/arm_model.hpp"
#include "controllers/cartesian_impedance.hpp"
#include "controllers/dressing_coordinate.hpp"
#include "controllers/optimal_stretch.hpp"
#include "controllers/posture_estimator.hpp"
#include "controllers/robot_state.hpp"

namespace armscye {

struct BimanualConfig {
  EstimatorConfig estimator{};
  OptimalStretchConfig stretch{};
  CartesianImpedanceConfig dressing{};  ///< the dressing robot's impedance
  DressingCurveConfig curve{};
  Calibration calibration{};  ///< D_T_I
  /// Direction towards the body in D's base frame [unit]; orients the arm-plane normal v.
  Eigen::Vector3d D_towards_body = Eigen::Vector3d::UnitY();
  bool stretch_enabled = true;  ///< false: robot I only holds its pose (ablation)
};

struct BimanualCommand {
  Torques tau_I;               ///< interactive robot, gravity excluded [Nm]
  Torques tau_D;               ///< dressing robot, gravity excluded [Nm]
  ArmPosture estimate;         ///< estimated posture, D's base frame [m]
  DressingCoordinate gripper;  ///< the dressing gripper in the estimated dressing coordinate
  double psi_estimate = 0.0;   ///< estimated elbow angle [rad]
};

class BimanualController {
 public:
  /// `initial_D` is the known starting posture in D's base frame; `state_I` the interactive
  /// robot's first state (its orientation is held). Throws on a degenerate posture.
  BimanualController(const BimanualConfig& config, const ArmPosture& initial_D,
                     const RobotState& state_I);

  /// One tick. Allocation free.
  BimanualCommand update(const RobotState& state_I, const RobotState& state_D, double dt);

  /// Dressing robot target in its base frame (set by the policy). Allocation free.
  void setDressingTarget(const CartesianTarget& target) { dressing_.setTarget(target); }

  const ArmModel& armModel() const { return model_; }
  const EstimatorState& estimator() const { return est_; }
  const DressingFrame& dressingFrame() const { return frame_; }

 private:
  BimanualConfig config_;
  ArmModel model_;
  EstimatorState est_;
  Eigen::Isometry3d I_T_D_;
  OptimalStretchController stretch_;
  CartesianImpedanceController hold_I_;
  CartesianImpedanceController dressing_;
  DressingFrame frame_;
};

}  // namespace armscye
