// The interactive robot's soft hand (a qbrobotics SoftHand in the paper) holding the person's hand.
//
// It is a compliant attachment, not a weld: a translational spring-damper between the grasp point
// on robot I (a fixed offset EE_p_hand in I's TCP frame) and the human hand p_h,
//   f_hand = K (p_grasp - p_h) + D (v_grasp - v_h),    |f_hand| <= max_force (saturated),
// applied to the hand as f_hand and to the robot as -f_hand at the grasp point, i.e. the wrench
// [-f_hand; r x (-f_hand)] at the TCP with r = R_W_EE EE_p_hand. Equal and opposite, so the pair
// exchanges no net momentum. No torque reaches the hand: the 4-DOF arm model has no wrist.
//
// Defaults. K = 800 N/m and D = 20 N s/m: a soft, lightly damped grip (a relaxed human hand in an
// underactuated soft hand deflects about a centimetre under the 5-10 N of a stretch). Explicit
// coupling at 1 kHz: K dt^2 / m = 8e-4 and D dt / m = 0.02 for the ~1 kg at the hand, far inside
// the stability limit. The force is clamped at max_force (60 N: beyond that the person would
// pull free); a stretch beyond release_stretch (0.15 m) means the hand has left the soft hand,
// which the scene reports as a failure.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace armscye {

/// Parameters of the soft-hand attachment.
struct SoftHandConfig {
  double stiffness = 800.0;                             ///< K [N/m]
  double damping = 20.0;                                ///< D [N s/m]
  double max_force = 60.0;                              ///< |f| clamp [N]
  double release_stretch = 0.15;                        ///< beyond: the hand is lost [m]
  Eigen::Vector3d EE_p_hand = Eigen::Vector3d::Zero();  ///< grasp point, TCP frame [m]
};

/// Throws std::invalid_argument naming the bad field (negative or non-finite values).
void validate(const SoftHandConfig& config);

/// The attachment force of one tick.
struct SoftHandForce {
  Eigen::Vector3d W_f_on_hand = Eigen::Vector3d::Zero();  ///< robot on hand [N], world
  Eigen::Matrix<double, 6, 1> W_F_on_robot =
      Eigen::Matrix<double, 6, 1>::Zero();  ///< hand on robot at the TCP [N, Nm], world
  double stretch = 0.0;                     ///< |p_grasp - p_h| [m]
  bool saturated = false;                   ///< |f| was clamped to max_force
  bool finite = true;     ///< false: a non-finite input; both forces are then zero
  bool released = false;  ///< stretch > release_stretch
};

/// World position of the grasp point for the TCP pose W_T_EE [m].
Eigen::Vector3d softHandGraspPoint(const SoftHandConfig& config, const Eigen::Isometry3d& W_T_EE);

/// The spring-damper force for the TCP pose and twist [v; w] (world, at the TCP) and the hand's
/// position and velocity (world). Allocation-free, never throws.
SoftHandForce softHandForce(const SoftHandConfig& config, const Eigen::Isometry3d& W_T_EE,
                            const Eigen::Matrix<double, 6, 1>& W_twist_EE,
                            const Eigen::Vector3d& W_p_h, const Eigen::Vector3d& W_v_h);

}  // namespace armscye
