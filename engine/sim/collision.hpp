// Collision checks between the person's arm and the dressing robot, on FCL (0.7, double).
//
// The arm is five convex primitives built from any ArmPosture (ground truth or the
// estimator's) and ArmRadii: capsules along shoulder-elbow and elbow-hand, spheres at the
// shoulder, the elbow and the hand. A tool (the dressing gripper, or any rigid set of robot
// primitives) is a list of primitives posed in its carrying frame (the EE frame).
//
// (a) checkTrajectory: continuous check of a planned sequence of EE poses. Between two
//     waypoints the pose is interpolated (translation linearly, rotation by slerp). Each
//     interval is swept by conservative advancement on FCL's exact distance: any tool point
//     moves at most B = |dp| + theta * rho_max per unit of interval time (theta the interval's
//     rotation angle, rho_max the tool's radius about the EE origin), so at clearance d no
//     contact can occur before t + (d - margin) / B. The interval is flagged once the clearance
//     falls to margin + tolerance. Equivalent to inflating every arm primitive by `margin`,
//     and it cannot step over a thin obstacle, unlike fixed sampling.
// (b) clearance / minimumClearance: signed surface distance (negative = penetration depth)
//     for one pose or an executed trajectory, with the nearest points and the arm part.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "controllers/arm_model.hpp"
#include "engine/sim/anthropometry.hpp"

namespace armscye {

enum class PrimitiveShape { sphere, capsule, box };

/// One convex primitive. A capsule runs along its local z, centred at its origin.
struct Primitive {
  PrimitiveShape shape = PrimitiveShape::sphere;
  double radius = 0.01;                                 ///< sphere, capsule [m]
  double length = 0.0;                                  ///< capsule: cap-centre distance [m]
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();   ///< box: full extents [m]
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< pose in the carrying frame
};

/// Franka Hand as primitives in the EE (TCP) frame: the hand body as a box behind the
/// flange-TCP offset and the two fingers as boxes around the TCP, opened by `opening` [m].
std::vector<Primitive> pandaGripperPrimitives(double opening = 0.0);

enum class ArmPart { shoulder, upper_arm, elbow, forearm, hand };
std::string armPartName(ArmPart part);

/// Closest approach between the arm and a tool.
struct Clearance {
  double distance = std::numeric_limits<double>::infinity();  ///< signed, [m]
  ArmPart arm_part = ArmPart::forearm;
  std::size_t tool_primitive = 0;
  std::size_t waypoint = 0;                            ///< minimumClearance only
  Eigen::Vector3d W_p_arm = Eigen::Vector3d::Zero();   ///< nearest point on the arm [m]
  Eigen::Vector3d W_p_tool = Eigen::Vector3d::Zero();  ///< nearest point on the tool [m]
};

/// Clearance at one EE pose (W_T_EE: EE frame in the world frame of the posture).
Clearance clearance(const ArmPosture& arm, const ArmRadii& radii, std::span<const Primitive> tool,
                    const Eigen::Isometry3d& W_T_EE);

/// Clearance of world-posed primitives (e.g. robot links posed by forward kinematics).
Clearance clearance(const ArmPosture& arm, const ArmRadii& radii,
                    std::span<const Primitive> world_primitives);

/// Minimum clearance over an executed trajectory of EE poses, and where it occurs.
Clearance minimumClearance(const ArmPosture& arm, const ArmRadii& radii,
                           std::span<const Primitive> tool,
                           std::span<const Eigen::Isometry3d> W_T_EE);

struct TrajectoryCheckConfig {
  double margin = 0.02;      ///< required clearance: arm radii inflated by this [m]
  double tolerance = 1e-4;   ///< advancement stops this close to the margin [m]
  double waypoint_dt = 0.0;  ///< time between waypoints [s]; 0: report no time
};

struct TrajectoryCheck {
  bool collides = false;
  std::size_t interval = 0;  ///< first colliding interval starts at this waypoint
  double fraction = 0.0;     ///< in [0, 1] along that interval
  double time = 0.0;         ///< (interval + fraction) * waypoint_dt [s]
  Clearance at_contact;      ///< clearance at the first contact pose
  Eigen::Isometry3d W_T_EE_contact = Eigen::Isometry3d::Identity();
  std::size_t distance_queries = 0;  ///< pose evaluations used (cost diagnostic)
};

/// Continuous check of a planned trajectory (see the file comment). Throws
/// std::invalid_argument on an empty tool or trajectory, a bad radius or config value, or a
/// non-finite pose.
TrajectoryCheck checkTrajectory(const ArmPosture& arm, const ArmRadii& radii,
                                std::span<const Primitive> tool,
                                std::span<const Eigen::Isometry3d> W_T_EE,
                                const TrajectoryCheckConfig& config = {});

/// Pose between a and b at fraction t in [0, 1]: linear translation, slerp rotation.
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t);

}  // namespace armscye
