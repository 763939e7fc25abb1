// The simulated person's arm: a rigid 4-DOF chain whose joints are exactly the angles
// q = [alpha, beta, phi, gamma] of controllers/arm_model.hpp, so ground truth and the
// estimator's q-hat live in one chart. The shoulder stays where it starts unless the behaviour
// prescribes its motion (human_motion.hpp): then q are the angles relative to the moving
// shoulder, the posture is the chain's translated by the shoulder's displacement, and the
// shoulder's acceleration a_s enters the dynamics as -J_com^T m a_s per segment (the arm in the
// shoulder's translating frame, where gravity is g - a_s).
//
// Dynamics M(q) ddq + C(q, dq) dq + G(q) = tau_human + tau_ext come from Orocos KDL
// (ChainDynParam) on a chain built to reproduce arm_model's forward kinematics: a fixed mount
// (R_ref, p_s), Rz(alpha), Ry(-beta), the upper arm to the elbow, Rz(phi), Ry(-gamma), the
// forearm to p_h. The hand is rigid with the forearm (no wrist joint in the 4-DOF model).
//
// Behaviour (controllers/README.md §8, interactive dressing conditions):
//   compliant      tau_human = -K (q - q_rest) - D dq + support_fraction G(q): the person
//                  relaxes towards a rest posture, carries part of the arm's weight, and
//                  follows a pull at the hand.
//   non_compliant  as compliant, plus the person pushes the hand with a constant force or
//                  towards a target (spring-damper, force-limited).
//   static_arm     the ablation: q is held, nothing moves (a moving shoulder carries the arm).
// Any mode but static_arm adds the person's own elbow torque (ElbowTorqueConfig) about phi.
//
// Integration: semi-implicit Euler at dt with the joint damping D taken implicitly,
//   (M + dt D) dq' = M dq + dt (tau_human_without_damping + tau_ext - C dq - G),  q' = q + dt dq';
// joint limits are inelastic stops (clamp q, zero the outward velocity). The step does not
// allocate or throw; a non-finite or runaway state sets `physics_failure` and freezes the arm.
// The energy error of a free, undamped swing is first order in dt (tested).
#pragma once

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <memory>
#include <span>
#include <string_view>

#include "controllers/arm_model.hpp"
#include "engine/sim/anthropometry.hpp"
#include "engine/sim/human_motion.hpp"

namespace armscye {

enum class HumanMode { compliant, non_compliant, static_arm };

/// Parses "compliant", "non_compliant", "static"; throws std::invalid_argument otherwise.
HumanMode humanModeFromName(std::string_view name);

/// How the person behaves; illustrative defaults for a relaxed, cooperative adult.
struct HumanBehaviourConfig {
  HumanMode mode = HumanMode::compliant;
  Eigen::Vector4d stiffness{8.0, 8.0, 4.0, 4.0};  ///< passive joint stiffness to q_rest [N m/rad]
  Eigen::Vector4d damping{1.5, 1.5, 0.6, 0.6};    ///< joint damping [N m s/rad]
  double support_fraction = 0.8;                  ///< share of G(q) the person carries, in [0, 1]
  // non_compliant only
  bool push_to_target = false;                             ///< false: constant W_push_force
  Eigen::Vector3d W_push_force = Eigen::Vector3d::Zero();  ///< constant push at the hand [N], world
  Eigen::Vector3d W_target_p_h = Eigen::Vector3d::Zero();  ///< hand target [m], world
  double target_stiffness = 150.0;                         ///< [N/m]
  double target_damping = 15.0;                            ///< [N s/m]
  double max_push_force = 15.0;  ///< the person's push is clipped to this norm [N]
  // a person who moves (beyond the paper); the defaults: no motion
  ShoulderMotionConfig shoulder_motion;  ///< prescribed shoulder drift and sway
  ElbowTorqueConfig elbow_torque;        ///< the person's own torque about phi
};

/// Joint range [rad]. Defaults: swing +-120 deg about the reference, elevation and forearm
/// deviation +-80 deg (inside the chart, away from its 90 deg singularities), elbow flexion
/// phi from -5 deg (slight hyperextension) to 150 deg (psi = 30 deg).
struct ArmJointLimits {
  Eigen::Vector4d q_min{-2.0944, -1.3963, -0.0873, -1.3963};  ///< [rad]
  Eigen::Vector4d q_max{2.0944, 1.3963, 2.6180, 1.3963};      ///< [rad]
};

struct HumanArmConfig {
  ArmBodyConfig body;  ///< lengths must equal the kinematic model's (checked)
  HumanBehaviourConfig behaviour;
  ArmJointLimits limits;
  Eigen::Vector3d W_gravity{0.0, 0.0, -9.81};  ///< [m/s^2], world
  double dt = 1e-3;                            ///< [s], the control rate
  double max_joint_speed = 50.0;               ///< beyond this the step flags a blow-up [rad/s]
};

/// Constant description of the simulated arm; build with makeHumanArmModel.
struct HumanArmModel {
  ArmModel kinematics;  ///< lengths, shoulder, chart
  ArmBody body;
  HumanBehaviourConfig behaviour;
  ArmJointLimits limits;
  ArmAngles q_rest = ArmAngles::Zero();  ///< rest posture of the compliant modes [rad]
  Eigen::Vector3d W_gravity{0.0, 0.0, -9.81};
  double dt = 1e-3;
  double max_joint_speed = 50.0;
  bool shoulder_moves = false;  ///< behaviour.shoulder_motion is not the still default
  KDL::Chain chain;             ///< mount, alpha, beta(+upper arm), phi, gamma(+forearm and hand)
};

/// Builds the model. Throws std::invalid_argument when the body lengths differ from the
/// kinematic model's by more than 1 mm, q_rest is outside the limits, or a parameter is
/// non-finite / out of range (the message names it).
HumanArmModel makeHumanArmModel(const ArmModel& kinematics, const ArmAngles& q_rest,
                                const HumanArmConfig& config = {});

/// Which rigid body a point force acts on; the hand belongs to the forearm body.
enum class ArmSegment { upper_arm, forearm };

/// A force applied at a point of one segment (e.g. the cloth pressing on the arm).
struct PointForce {
  ArmSegment segment = ArmSegment::forearm;
  Eigen::Vector3d W_p = Eigen::Vector3d::Zero();  ///< application point [m], world
  Eigen::Vector3d W_f = Eigen::Vector3d::Zero();  ///< force [N], world
};

/// External inputs of one tick.
struct HumanArmInput {
  Eigen::Vector3d W_f_hand = Eigen::Vector3d::Zero();  ///< at p_h, from the soft hand [N], world
  std::span<const PointForce> segment_forces;          ///< e.g. cloth contact forces
};

struct HumanArmWorkspace;  // KDL solvers bound to a private copy of the chain

/// Mutable state of the arm; owns the solvers, so copies are independent.
class HumanArmState {
 public:
  HumanArmState();
  HumanArmState(const HumanArmState& other);
  HumanArmState& operator=(const HumanArmState& other);
  HumanArmState(HumanArmState&&) noexcept;
  HumanArmState& operator=(HumanArmState&&) noexcept;
  ~HumanArmState();

  ArmAngles q = ArmAngles::Zero();                      ///< [rad]
  Eigen::Vector4d dq = Eigen::Vector4d::Zero();         ///< [rad/s]
  double t = 0.0;                                       ///< simulated time [s]
  bool physics_failure = false;                         ///< NaN or runaway speed; the arm is frozen
  ArmPosture posture;                                   ///< ground truth {p_s, p_e, p_h} [m], world
  Eigen::Vector3d W_v_h = Eigen::Vector3d::Zero();      ///< hand velocity [m/s], world
  Eigen::Vector4d tau_ext = Eigen::Vector4d::Zero();    ///< last external joint torque [N m]
  Eigen::Vector4d tau_human = Eigen::Vector4d::Zero();  ///< last muscle torque [N m]
  Eigen::Vector3d W_f_push = Eigen::Vector3d::Zero();   ///< last non-compliant push [N]
  Eigen::Vector3d W_d_shoulder = Eigen::Vector3d::Zero();  ///< shoulder's displacement [m]
  Eigen::Vector3d W_v_shoulder = Eigen::Vector3d::Zero();  ///< shoulder's velocity [m/s]

  std::unique_ptr<HumanArmWorkspace> workspace;
};

/// State at rest with q (default: the model's q_rest). Throws if q is outside the limits.
HumanArmState makeHumanArmState(const HumanArmModel& model);
HumanArmState makeHumanArmState(const HumanArmModel& model, const ArmAngles& q);

/// Advances one tick of model.dt. No allocation, no throw.
void stepHumanArm(const HumanArmModel& model, HumanArmState& state, const HumanArmInput& input);

/// Rigid-body terms at (q, dq), from KDL.
struct ArmDynamicsTerms {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();  ///< joint-space inertia [kg m^2]
  Eigen::Vector4d c = Eigen::Vector4d::Zero();  ///< Coriolis/centrifugal C(q, dq) dq [N m]
  Eigen::Vector4d g = Eigen::Vector4d::Zero();  ///< gravity torque G(q) [N m]
};
ArmDynamicsTerms armDynamics(const HumanArmModel& model, const ArmAngles& q,
                             const Eigen::Vector4d& dq);

/// Joint torque of the shoulder's acceleration W_a_s [m/s^2] on the arm at q: the d'Alembert
/// force -m a_s at each segment's centre of mass, -sum J_com^T m a_s [N m].
Eigen::Vector4d baseAccelerationTorque(const HumanArmModel& model, const ArmAngles& q,
                                       const Eigen::Vector3d& W_a_s);

/// KDL forward kinematics of the chain (the contract: equals forwardKinematics()).
ArmPosture kdlForwardKinematics(const HumanArmModel& model, const ArmAngles& q);
/// KDL 6x4 geometric Jacobian at the hand, rows [v; w], world axes.
Eigen::Matrix<double, 6, 4> kdlHandJacobian(const HumanArmModel& model, const ArmAngles& q);

/// World position of the upper-arm, forearm and hand centres of mass [m].
struct ArmComPositions {
  Eigen::Vector3d upper_arm, forearm, hand;
};
ArmComPositions comPositions(const HumanArmModel& model, const ArmAngles& q);

/// Total kinetic plus gravitational potential energy [J] (potential zero at the shoulder).
double mechanicalEnergy(const HumanArmModel& model, const HumanArmState& state);

}  // namespace armscye
