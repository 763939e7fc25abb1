// Franka Emika Panda rigid-body model: the URDF (assets/robots/panda.urdf) parsed with urdfdom
// and converted to an Orocos KDL chain base -> TCP; kinematics and dynamics come from KDL's
// solvers (ChainFkSolverPos_recursive, ChainJntToJacSolver, ChainDynParam), never from
// hand-written equations.
//
// Model vs data. `PandaModel` is const after construction (the chain, the joint limits, the
// collision primitives) and may be shared by several robots. `PandaData` is one robot's
// mutable workspace: KDL solvers allocate when they are built, so they live there and the
// per-tick queries below do not allocate. Both KDL and this file are single-threaded per
// PandaData; do not share one PandaData (or one PandaModel's chain) between threads, because
// KDL joints cache their last pose internally.
//
// Frames and conventions (libfranka's): base frame O = panda_link0; EE = the hand TCP
// (panda_hand_tcp, 0.1034 m beyond the hand's base, rotated -pi/4 about the flange z axis);
// the zero Jacobian maps dq to the TCP twist [v; w] in the base frame, reference point at the
// TCP; RobotState arrays are column-major.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <memory>
#include <string>
#include <vector>

#include "controllers/panda_types.hpp"
#include "controllers/robot_state.hpp"

namespace armscye {

/// Torque-rate limit of every Panda joint (Franka documentation) [Nm/s]. URDF has no field
/// for it, so the model holds it here.
inline constexpr double kPandaTorqueRateLimit = 1000.0;

/// The shipped Panda URDF inside the source tree.
std::string defaultPandaUrdfPath();

/// Joint limits read from the URDF `<limit>` elements (plus the torque-rate constant).
struct PandaJointLimits {
  Vector7d q_min = Vector7d::Zero();                              ///< lower position limit [rad]
  Vector7d q_max = Vector7d::Zero();                              ///< upper position limit [rad]
  Vector7d dq_max = Vector7d::Zero();                             ///< velocity limit [rad/s]
  Vector7d tau_max = Vector7d::Zero();                            ///< torque limit [Nm]
  Vector7d dtau_max = Vector7d::Constant(kPandaTorqueRateLimit);  ///< torque-rate limit [Nm/s]
};

/// One URDF `<collision>` primitive of a link, for collision checking (FCL) and rendering.
struct PandaCollisionShape {
  enum class Type { sphere, cylinder, box };
  std::string link;  ///< URDF link name
  /// Index into PandaModel::linkNames() whose frame carries the shape: 0 = base link,
  /// i >= 1 = tip of chain segment i - 1.
  int frame = 0;
  Type type = Type::sphere;
  /// kSphere: (radius, 0, 0); kCylinder: (radius, length, 0), axis along z; kBox: full edge
  /// lengths (x, y, z) [m].
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d L_T_S = Eigen::Isometry3d::Identity();  ///< shape pose in its link frame
};

/// Const Panda description built once from a URDF.
class PandaModel {
 public:
  /// Parses `urdf_path` and builds the chain from `base_link` to `tip_link`. Throws
  /// std::runtime_error naming the file and what is wrong: missing/unreadable file, invalid
  /// URDF, unknown link, tip not below base, not exactly 7 revolute joints, a movable joint
  /// without <limit>, a mesh collision geometry, non-physical inertia.
  explicit PandaModel(const std::string& urdf_path = defaultPandaUrdfPath(),
                      const std::string& base_link = "panda_link0",
                      const std::string& tip_link = "panda_hand_tcp");

  const KDL::Chain& chain() const { return *chain_; }
  std::shared_ptr<const KDL::Chain> sharedChain() const { return chain_; }
  const PandaJointLimits& limits() const { return limits_; }
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  /// Frame names: the base link, then the child link of every chain segment (size
  /// chain().getNrOfSegments() + 1).
  const std::vector<std::string>& linkNames() const { return link_names_; }
  const std::vector<PandaCollisionShape>& collisionShapes() const { return collision_shapes_; }
  /// Total mass of the moving links (segments of the chain) [kg].
  double movingMass() const { return moving_mass_; }
  const std::string& urdfPath() const { return urdf_path_; }

 private:
  std::string urdf_path_;
  std::shared_ptr<const KDL::Chain> chain_;
  PandaJointLimits limits_;
  std::vector<std::string> joint_names_;
  std::vector<std::string> link_names_;
  std::vector<PandaCollisionShape> collision_shapes_;
  double moving_mass_ = 0.0;
};

/// Mutable per-robot workspace: KDL solvers and scratch arrays sized for the model.
struct PandaData {
  /// `B_g`: gravity in the robot base frame [m/s^2] (R_BW W_g for a tilted base).
  explicit PandaData(const PandaModel& model,
                     const Eigen::Vector3d& B_g = Eigen::Vector3d(0.0, 0.0, -9.81));

  std::shared_ptr<const KDL::Chain> chain;  ///< keeps the solvers' chain alive
  Eigen::Vector3d B_g;                      ///< gravity the dynamics use, base frame [m/s^2]
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> jacobian;
  std::unique_ptr<KDL::ChainDynParam> dynamics;
  KDL::JntArray q, dq, tau;
  KDL::Jacobian J;
  KDL::JntSpaceInertiaMatrix M;
  KDL::Frame frame;
};

/// Pose of linkNames()[frame] in the base frame (frame = linkNames().size() - 1 is the TCP).
Eigen::Isometry3d linkPose(const PandaModel& model, PandaData& data, const Vector7d& q, int frame);
/// O_T_EE: TCP pose in the base frame.
Eigen::Isometry3d tcpPose(const PandaModel& model, PandaData& data, const Vector7d& q);
/// 6x7 zero Jacobian of the TCP, rows [v; w], base frame.
Jacobian6x7 zeroJacobian(const PandaModel& model, PandaData& data, const Vector7d& q);
/// Joint-space mass matrix M(q) [kg m^2] (KDL ChainDynParam).
Matrix7d massMatrix(const PandaModel& model, PandaData& data, const Vector7d& q);
/// Coriolis and centrifugal torques C(q, dq) dq [Nm].
Vector7d coriolisTorques(const PandaModel& model, PandaData& data, const Vector7d& q,
                         const Vector7d& dq);
/// Gravity torques G(q) for data.B_g [Nm] (the torque that holds the robot still).
Vector7d gravityTorques(const PandaModel& model, PandaData& data, const Vector7d& q);

/// Fills q, dq, O_T_EE, zero_jacobian, mass, coriolis and gravity of `state` (tau_J_d is left
/// as it is). Allocation-free.
void computeRobotState(const PandaModel& model, PandaData& data, const Vector7d& q,
                       const Vector7d& dq, RobotState& state);

/// Column-major 4x4 array (RobotState::O_T_EE) <-> isometry.
Eigen::Isometry3d isometryFromColumnMajor(const std::array<double, 16>& T);
std::array<double, 16> columnMajorFromIsometry(const Eigen::Isometry3d& T);

}  // namespace armscye
