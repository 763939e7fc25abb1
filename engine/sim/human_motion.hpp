// A person who moves during dressing (beyond the paper, whose estimator assumes a still
// shoulder): the shoulder's prescribed drift and the person's own torque at the elbow.
//
// Shoulder. The person leans or shifts in the chair: the shoulder joint is displaced from its
// start by d(t) = ramp + sway, kinematically (the trunk's motion is prescribed, not simulated):
//   ramp   d_r(t) = W_ramp * s((t - ramp_start) / ramp_duration), s(u) = 10u^3 - 15u^4 + 6u^5
//          (minimum jerk: velocity and acceleration are zero at both ends), 0 before, W_ramp after;
//   sway   d_w(t) = W_sway_amplitude * sin(2 pi (t - sway_start) / sway_period) from sway_start
//          on (it starts at its peak speed: a step in the shoulder's velocity, no impulse).
// The arm's joints keep their angles relative to the moving shoulder, and the shoulder's
// acceleration enters their dynamics as a d'Alembert force -m a at each segment's centre of mass
// (human_arm.hpp). The cloth world's trunk and girdle translate with the shoulder (the shoulder
// is part of the trunk; a trunk left behind would tear the girdle off the arm).
//
// Elbow. The person flexes (or extends) the elbow on their own: a torque about the flexion joint
// phi (+ flexes, i.e. resists robot I's stretch; - extends) ramped linearly from 0 to
// `torque_Nm` over ramp_s from start_s, held for hold_s, ramped back to 0 over ramp_s. Added to
// the muscle torque of the compliant and non-compliant modes; the static ablation holds q.
//
// The defaults mean no motion: nothing changes and the twin runs bit for bit as without them.
#pragma once

#include <Eigen/Core>
#include <limits>

namespace armscye {

struct ShoulderMotionConfig {
  Eigen::Vector3d W_ramp = Eigen::Vector3d::Zero();  ///< displacement at the ramp's end [m], world
  double ramp_start_s = 0.0;                         ///< [s] after the episode's start
  double ramp_duration_s = 2.0;                      ///< [s], > 0
  Eigen::Vector3d W_sway_amplitude = Eigen::Vector3d::Zero();  ///< [m], world
  double sway_period_s = 4.0;                                  ///< [s], > 0
  double sway_start_s = 0.0;                                   ///< [s]
};

struct ElbowTorqueConfig {
  double torque_Nm = 0.0;  ///< about phi [N m]: + flexes the elbow (resists the stretch)
  double start_s = 0.0;    ///< [s]
  double ramp_s = 0.5;     ///< rise (and fall) time [s], > 0
  double hold_s = std::numeric_limits<double>::infinity();  ///< [s] at full torque; inf: to the end
};

/// The shoulder's displacement from its start and its derivatives at one time, world [m, m/s,
/// m/s^2].
struct ShoulderKinematics {
  Eigen::Vector3d W_d = Eigen::Vector3d::Zero();
  Eigen::Vector3d W_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d W_a = Eigen::Vector3d::Zero();
};

/// True when the shoulder ever moves (a non-zero ramp or sway).
bool shoulderMoves(const ShoulderMotionConfig& config);
/// True when the elbow torque is ever non-zero.
bool elbowTorqueActs(const ElbowTorqueConfig& config);

/// The profile at time t [s] (episode time, 0 at the start).
ShoulderKinematics shoulderKinematics(const ShoulderMotionConfig& config, double t);
/// The elbow torque at time t [N m].
double elbowTorque(const ElbowTorqueConfig& config, double t);

/// Throws std::invalid_argument naming the field on a non-finite vector, a negative start, or a
/// non-positive duration / period / ramp, or a negative hold.
void validateShoulderMotion(const ShoulderMotionConfig& config);
void validateElbowTorque(const ElbowTorqueConfig& config);

}  // namespace armscye
