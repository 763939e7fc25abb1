#include "controllers/bimanual_controller.hpp"

namespace armscye {

BimanualController::BimanualController(const BimanualConfig& config, const ArmPosture& initial_D,
                                       const RobotState& state_I)
    : config_(config),
      model_(makeArmModel(initial_D, config.D_towards_body)),
      est_(initEstimator(model_, initial_D)),
      I_T_D_(config.calibration.D_T_I.inverse()),
      stretch_(config.stretch),
      hold_I_(config.stretch.impedance),
      dressing_(config.dressing) {
  stretch_.holdCurrentOrientation(state_I);
  hold_I_.setTarget(toCartesianTarget(state_I));
  frame_ = makeDressingFrame(est_.posture, config_.D_towards_body, config_.curve);
}

BimanualCommand BimanualController::update(const RobotState& state_I, const RobotState& state_D,
                                           double dt) {
  BimanualCommand cmd;
  // 1. posture estimate from the interactive robot's end effector alone (4), (10)
  const Eigen::Vector3d p_h_D = handInDressingFrame(config_.calibration, state_I.O_T_EE);
  estimateStep(model_, config_.estimator, est_, p_h_D);
  cmd.estimate = est_.posture;
  cmd.psi_estimate = elbowAngle(est_.posture);

  // 2. interactive robot: optimal stretch along the estimated shoulder->hand, in I's frame
  if (config_.stretch_enabled) {
    stretch_.setPosture(I_T_D_ * est_.posture.p_s, I_T_D_ * est_.posture.p_h);
    cmd.tau_I = stretch_.update(state_I, dt);
  } else {
    cmd.tau_I = hold_I_.update(state_I, dt);
  }

  // 3. the gripper in the dressing coordinate of the estimated posture
  frame_ = makeDressingFrame(est_.posture, config_.D_towards_body, config_.curve);
  const Eigen::Vector3d x_D(state_D.O_T_EE[12], state_D.O_T_EE[13], state_D.O_T_EE[14]);
  cmd.gripper = toDressingCoordinate(frame_, x_D);

  // 4. dressing robot: impedance towards the policy's target
  cmd.tau_D = dressing_.update(state_D, dt);
  return cmd;
}

}  // namespace armscye
