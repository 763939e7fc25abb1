#include "engine/sim/panda_model.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/io/asset_dir.hpp"

namespace armscye {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("Panda URDF '" + path + "': " + what);
}

Eigen::Isometry3d toEigen(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

KDL::Frame toKdl(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation().x(), T.translation().y(), T.translation().z()));
}

// URDF inertia is about the COM in the <inertial> origin frame; KDL wants it about the COM
// in the link frame, so rotate it: I_L = R I R^T.
KDL::RigidBodyInertia toKdl(const urdf::Inertial& inertial, const std::string& path,
                            const std::string& link) {
  Eigen::Matrix3d I;
  I << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz,
      inertial.ixz, inertial.iyz, inertial.izz;
  if (!std::isfinite(inertial.mass) || inertial.mass < 0.0 || !I.allFinite()) {
    fail(path, "link '" + link + "': <inertial> mass must be finite and >= 0, inertia finite");
  }
  // Physical inertia: positive semi-definite with the triangle inequality on its eigenvalues.
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  const double tol = 1e-12;
  if (e.minCoeff() < -tol || e(0) + e(1) < e(2) - tol) {
    std::ostringstream msg;
    msg << "link '" << link << "': <inertia> is not physical (principal moments " << e.transpose()
        << " kg m^2 must be >= 0 and satisfy the triangle inequality)";
    fail(path, msg.str());
  }
  const Eigen::Isometry3d T = toEigen(inertial.origin);
  const Eigen::Matrix3d I_L = T.linear() * I * T.linear().transpose();
  const Eigen::Vector3d c = T.translation();
  return KDL::RigidBodyInertia(
      inertial.mass, KDL::Vector(c.x(), c.y(), c.z()),
      KDL::RotationalInertia(I_L(0, 0), I_L(1, 1), I_L(2, 2), I_L(0, 1), I_L(0, 2), I_L(1, 2)));
}

void appendCollisionShapes(const urdf::Link& link, int frame, const std::string& path,
                           std::vector<PandaCollisionShape>& shapes) {
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) {
      continue;
    }
    PandaCollisionShape shape;
    shape.link = link.name;
    shape.frame = frame;
    shape.L_T_S = toEigen(collision->origin);
    const urdf::Geometry& g = *collision->geometry;
    switch (g.type) {
      case urdf::Geometry::SPHERE:
        shape.type = PandaCollisionShape::Type::sphere;
        shape.size = {static_cast<const urdf::Sphere&>(g).radius, 0.0, 0.0};
        break;
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        shape.type = PandaCollisionShape::Type::cylinder;
        shape.size = {c.radius, c.length, 0.0};
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        shape.type = PandaCollisionShape::Type::box;
        shape.size = {b.dim.x, b.dim.y, b.dim.z};
        break;
      }
      default:
        fail(path, "link '" + link.name +
                       "': collision geometry must be a primitive (sphere, cylinder, box), not a "
                       "mesh");
    }
    if (!shape.size.allFinite() || shape.size.minCoeff() < 0.0 || shape.size.x() <= 0.0) {
      fail(path, "link '" + link.name + "': collision primitive has a non-positive size");
    }
    shapes.push_back(shape);
  }
}

// Reads and parses the file (urdfdom does the XML and the URDF schema).
urdf::ModelInterfaceSharedPtr readUrdf(const std::string& urdf_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(urdf_path, ec)) {
    fail(urdf_path, "file not found (or not a regular file)");
  }
  std::ifstream in(urdf_path);
  if (!in) {
    fail(urdf_path, "cannot open file for reading");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(buffer.str());
  if (!urdf) {
    fail(urdf_path,
         "not a valid URDF (urdfdom rejected it: malformed XML, a missing <robot>, a joint "
         "without a parent/child link or a revolute joint without <limit>)");
  }
  return urdf;
}

// The links from below `base` down to `tip`, through parent links.
std::vector<urdf::LinkConstSharedPtr> linksBetween(const urdf::LinkConstSharedPtr& base,
                                                   const urdf::LinkConstSharedPtr& tip,
                                                   const std::string& base_link,
                                                   const std::string& tip_link,
                                                   const std::string& urdf_path) {
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr link = tip; link != base; link = link->getParent()) {
    if (!link->getParent()) {
      fail(urdf_path, "tip link '" + tip_link + "' is not below base link '" + base_link + "'");
    }
    path.push_back(link);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// The revolute joints' limits and names, base to tip.
struct JointLimitLists {
  std::vector<double> q_min, q_max, dq_max, tau_max;
  std::vector<std::string> names;
};

// The KDL joint of a URDF joint at `F_parent_joint`, with its axis in the parent frame; a
// revolute joint's limits and name go to `limits`.
KDL::Joint kdlJoint(const urdf::Joint& joint, const Eigen::Isometry3d& P_T_J,
                    const KDL::Frame& F_parent_joint, const std::string& urdf_path,
                    JointLimitLists& limits) {
  switch (joint.type) {
    case urdf::Joint::FIXED:
      return KDL::Joint(joint.name, KDL::Joint::Fixed);
    case urdf::Joint::REVOLUTE: {
      const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-9) {
        fail(urdf_path, "joint '" + joint.name + "': <axis> must be a non-zero vector");
      }
      const Eigen::Vector3d axis_P = P_T_J.linear() * axis.normalized();
      const KDL::Joint kdl_joint(joint.name, F_parent_joint.p,
                                 KDL::Vector(axis_P.x(), axis_P.y(), axis_P.z()),
                                 KDL::Joint::RotAxis);
      if (!joint.limits) {
        fail(urdf_path, "joint '" + joint.name + "': revolute joint needs a <limit>");
      }
      const urdf::JointLimits& l = *joint.limits;
      if (!(l.lower < l.upper) || !(l.velocity > 0.0) || !(l.effort > 0.0)) {
        fail(urdf_path, "joint '" + joint.name +
                            "': <limit> needs lower < upper, velocity > 0 and effort > 0");
      }
      limits.q_min.push_back(l.lower);
      limits.q_max.push_back(l.upper);
      limits.dq_max.push_back(l.velocity);
      limits.tau_max.push_back(l.effort);
      limits.names.push_back(joint.name);
      return kdl_joint;
    }
    default:
      fail(urdf_path, "joint '" + joint.name +
                          "': only revolute and fixed joints are supported between base and tip");
  }
}

}  // namespace

std::string defaultPandaUrdfPath() {
  return assetPath("robots/panda.urdf");
}

PandaModel::PandaModel(const std::string& urdf_path, const std::string& base_link,
                       const std::string& tip_link)
    : urdf_path_(urdf_path) {
  // 1. Read and parse the file.
  const urdf::ModelInterfaceSharedPtr urdf = readUrdf(urdf_path);
  const urdf::LinkConstSharedPtr base = urdf->getLink(base_link);
  if (!base) {
    fail(urdf_path, "base link '" + base_link + "' not found");
  }
  const urdf::LinkConstSharedPtr tip = urdf->getLink(tip_link);
  if (!tip) {
    fail(urdf_path, "tip link '" + tip_link + "' not found");
  }

  // 2. Path tip -> base through parent links.
  const std::vector<urdf::LinkConstSharedPtr> path =
      linksBetween(base, tip, base_link, tip_link, urdf_path);

  // 3. One KDL segment per child link: joint at the URDF joint origin, axis in the parent
  //    frame, inertia in the child link frame (the segment's tip frame).
  auto chain = std::make_shared<KDL::Chain>();
  link_names_.push_back(base_link);
  appendCollisionShapes(*base, 0, urdf_path, collision_shapes_);
  JointLimitLists lim;
  for (const auto& link : path) {
    const urdf::Joint& joint = *link->parent_joint;
    const Eigen::Isometry3d P_T_J = toEigen(joint.parent_to_joint_origin_transform);
    const KDL::Frame F_parent_joint = toKdl(P_T_J);
    const KDL::Joint kdl_joint = kdlJoint(joint, P_T_J, F_parent_joint, urdf_path, lim);
    KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();
    if (link->inertial) {
      inertia = toKdl(*link->inertial, urdf_path, link->name);
      moving_mass_ += link->inertial->mass;
    }
    chain->addSegment(KDL::Segment(link->name, kdl_joint, F_parent_joint, inertia));
    link_names_.push_back(link->name);
    appendCollisionShapes(*link, static_cast<int>(link_names_.size()) - 1, urdf_path,
                          collision_shapes_);
  }
  if (chain->getNrOfJoints() != static_cast<unsigned>(kPandaDof)) {
    fail(urdf_path, "expected " + std::to_string(kPandaDof) + " revolute joints from '" +
                        base_link + "' to '" + tip_link + "', found " +
                        std::to_string(chain->getNrOfJoints()));
  }
  joint_names_ = std::move(lim.names);
  for (int i = 0; i < kPandaDof; ++i) {
    limits_.q_min(i) = lim.q_min[static_cast<std::size_t>(i)];
    limits_.q_max(i) = lim.q_max[static_cast<std::size_t>(i)];
    limits_.dq_max(i) = lim.dq_max[static_cast<std::size_t>(i)];
    limits_.tau_max(i) = lim.tau_max[static_cast<std::size_t>(i)];
  }
  chain_ = std::move(chain);
}

PandaData::PandaData(const PandaModel& model, const Eigen::Vector3d& B_gravity)
    : chain(model.sharedChain()),
      B_g(B_gravity),
      fk(std::make_unique<KDL::ChainFkSolverPos_recursive>(*chain)),
      jacobian(std::make_unique<KDL::ChainJntToJacSolver>(*chain)),
      dynamics(std::make_unique<KDL::ChainDynParam>(
          *chain, KDL::Vector(B_gravity.x(), B_gravity.y(), B_gravity.z()))),
      q(chain->getNrOfJoints()),
      dq(chain->getNrOfJoints()),
      tau(chain->getNrOfJoints()),
      J(chain->getNrOfJoints()),
      M(chain->getNrOfJoints()) {
  if (!B_g.allFinite()) {
    throw std::invalid_argument("PandaData: gravity B_g must be finite");
  }
}

namespace {

void load(KDL::JntArray& dst, const Vector7d& src) {
  for (int i = 0; i < kPandaDof; ++i) {
    dst(static_cast<unsigned>(i)) = src(i);
  }
}

Eigen::Isometry3d toEigen(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      T.linear()(r, c) = F.M(static_cast<unsigned>(r), static_cast<unsigned>(c));
    }
    T.translation()(r) = F.p(static_cast<unsigned>(r));
  }
  return T;
}

}  // namespace

Eigen::Isometry3d linkPose(const PandaModel& model, PandaData& data, const Vector7d& q, int frame) {
  const int n = static_cast<int>(model.linkNames().size());
  if (frame < 0 || frame >= n) {
    return Eigen::Isometry3d::Identity();
  }
  load(data.q, q);
  data.fk->JntToCart(data.q, data.frame, frame);
  return toEigen(data.frame);
}

Eigen::Isometry3d tcpPose(const PandaModel& model, PandaData& data, const Vector7d& q) {
  (void)model;
  load(data.q, q);
  data.fk->JntToCart(data.q, data.frame);
  return toEigen(data.frame);
}

Jacobian6x7 zeroJacobian(const PandaModel& model, PandaData& data, const Vector7d& q) {
  (void)model;
  load(data.q, q);
  data.jacobian->JntToJac(data.q, data.J);
  return data.J.data;
}

Matrix7d massMatrix(const PandaModel& model, PandaData& data, const Vector7d& q) {
  (void)model;
  load(data.q, q);
  data.dynamics->JntToMass(data.q, data.M);
  return data.M.data;
}

Vector7d coriolisTorques(const PandaModel& model, PandaData& data, const Vector7d& q,
                         const Vector7d& dq) {
  (void)model;
  load(data.q, q);
  load(data.dq, dq);
  data.dynamics->JntToCoriolis(data.q, data.dq, data.tau);
  return data.tau.data;
}

Vector7d gravityTorques(const PandaModel& model, PandaData& data, const Vector7d& q) {
  (void)model;
  load(data.q, q);
  data.dynamics->JntToGravity(data.q, data.tau);
  return data.tau.data;
}

void computeRobotState(const PandaModel& model, PandaData& data, const Vector7d& q,
                       const Vector7d& dq, RobotState& state) {
  (void)model;
  load(data.q, q);
  load(data.dq, dq);
  Eigen::Map<Vector7d>(state.q.data()) = q;
  Eigen::Map<Vector7d>(state.dq.data()) = dq;

  data.fk->JntToCart(data.q, data.frame);
  state.O_T_EE = columnMajorFromIsometry(toEigen(data.frame));

  data.jacobian->JntToJac(data.q, data.J);
  Eigen::Map<Jacobian6x7>(state.zero_jacobian.data()) = data.J.data;

  data.dynamics->JntToMass(data.q, data.M);
  Eigen::Map<Matrix7d>(state.mass.data()) = data.M.data;

  data.dynamics->JntToCoriolis(data.q, data.dq, data.tau);
  Eigen::Map<Vector7d>(state.coriolis.data()) = data.tau.data;

  data.dynamics->JntToGravity(data.q, data.tau);
  Eigen::Map<Vector7d>(state.gravity.data()) = data.tau.data;
}

Eigen::Isometry3d isometryFromColumnMajor(const std::array<double, 16>& T) {
  Eigen::Isometry3d out;
  out.matrix() = Eigen::Map<const Eigen::Matrix4d>(T.data());
  return out;
}

std::array<double, 16> columnMajorFromIsometry(const Eigen::Isometry3d& T) {
  std::array<double, 16> out{};
  Eigen::Map<Eigen::Matrix4d>(out.data()) = T.matrix();
  return out;
}

}  // namespace armscye
