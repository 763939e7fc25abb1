// PandaModel: URDF -> KDL conversion, kinematics against published values and finite
// differences, dynamics against independent KDL paths and energy arguments.
#include "engine/sim/panda_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <memory>
#include <random>
#include <string>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vector7d readyPose() {
  return (Vector7d() << 0.0, -kPi / 4, 0.0, -3 * kPi / 4, 0.0, kPi / 2, kPi / 4).finished();
}

const PandaModel& model() {
  static const PandaModel m;
  return m;
}

// Seeded random configurations strictly inside the joint limits.
std::vector<Vector7d> randomConfigurations(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  const PandaJointLimits& l = model().limits();
  std::vector<Vector7d> out;
  for (int k = 0; k < n; ++k) {
    Vector7d q;
    for (int i = 0; i < kPandaDof; ++i) {
      q(i) = l.q_min(i) + u(rng) * (l.q_max(i) - l.q_min(i));
    }
    out.push_back(q);
  }
  return out;
}

// Rotation vector of R (axis * angle), for orientation finite differences.
Eigen::Vector3d logRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

std::string writeTempFile(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test_tmp";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string exceptionMessage(const std::string& path) {
  try {
    PandaModel m(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PandaModel, ChainHasSevenJointsAndTheHand) {
  const PandaModel& m = model();
  EXPECT_EQ(m.chain().getNrOfJoints(), 7u);
  EXPECT_EQ(m.chain().getNrOfSegments(), 10u);  // 7 links, flange, hand, TCP
  ASSERT_EQ(m.jointNames().size(), 7u);
  EXPECT_EQ(m.jointNames().front(), "panda_joint1");
  EXPECT_EQ(m.jointNames().back(), "panda_joint7");
  EXPECT_EQ(m.linkNames().front(), "panda_link0");
  EXPECT_EQ(m.linkNames().back(), "panda_hand_tcp");
  // Gaz et al. link masses 1-7 (16.06 kg) plus the 0.73 kg hand.
  EXPECT_NEAR(m.movingMass(), 16.062132 + 0.73, 1e-6);
}

TEST(PandaModel, JointLimitsComeFromTheUrdf) {
  const PandaJointLimits& l = model().limits();
  const Vector7d q_max =
      (Vector7d() << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973).finished();
  const Vector7d q_min =
      (Vector7d() << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973).finished();
  const Vector7d dq_max = (Vector7d() << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61).finished();
  const Vector7d tau_max = (Vector7d() << 87, 87, 87, 87, 12, 12, 12).finished();
  EXPECT_TRUE(l.q_max.isApprox(q_max, 1e-12));
  EXPECT_TRUE(l.q_min.isApprox(q_min, 1e-12));
  EXPECT_TRUE(l.dq_max.isApprox(dq_max, 1e-12));
  EXPECT_TRUE(l.tau_max.isApprox(tau_max, 1e-12));
  EXPECT_TRUE((l.dtau_max.array() == 1000.0).all());
}

TEST(PandaModel, ReadyPoseTcpMatchesFranka) {
  PandaData data(model());
  const Eigen::Isometry3d O_T_EE = tcpPose(model(), data, readyPose());
  EXPECT_NEAR(O_T_EE.translation().x(), 0.3069, 1e-3);
  EXPECT_NEAR(O_T_EE.translation().y(), 0.0, 1e-3);
  EXPECT_NEAR(O_T_EE.translation().z(), 0.4869, 1e-3);
  // Franka's ready pose points the hand straight down with x_EE along the base x.
  const Eigen::Matrix3d R_expected = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  EXPECT_LT((O_T_EE.linear() - R_expected).norm(), 1e-9);
}

TEST(PandaModel, ZeroPoseIsTheStretchedArm) {
  // q = 0: x = a4 + a5 + a7 = 0.088, z = d1 + d3 + d5 - flange - hand TCP.
  PandaData data(model());
  const Eigen::Isometry3d O_T_EE = tcpPose(model(), data, Vector7d::Zero());
  EXPECT_NEAR(O_T_EE.translation().x(), 0.088, 1e-9);
  EXPECT_NEAR(O_T_EE.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(O_T_EE.translation().z(), 0.333 + 0.316 + 0.384 - 0.107 - 0.1034, 1e-9);
}

TEST(PandaModel, JacobianMatchesFiniteDifferencesOfFk) {
  PandaData data(model());
  const double h = 1e-6;
  for (const Vector7d& q : randomConfigurations(20, 11)) {
    const Jacobian6x7 J = zeroJacobian(model(), data, q);
    const Eigen::Isometry3d T0 = tcpPose(model(), data, q);
    for (int i = 0; i < kPandaDof; ++i) {
      Vector7d qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Eigen::Isometry3d T_p = tcpPose(model(), data, qp);
      const Eigen::Isometry3d T_m = tcpPose(model(), data, qm);
      const Eigen::Vector3d v = (T_p.translation() - T_m.translation()) / (2 * h);
      // Angular velocity in the base frame: log(R(q+h) R(q-h)^T) / 2h.
      const Eigen::Vector3d w = logRotation(T_p.linear() * T_m.linear().transpose()) / (2 * h);
      EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-7) << "joint " << i;
      EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-7) << "joint " << i;
    }
    (void)T0;
  }
}

// Potential energy V(q) = -sum_i m_i g . c_i(q) with the COM of every segment from KDL FK;
// G = dV/dq by central differences. Independent of ChainDynParam's RNE.
double potentialEnergy(const PandaModel& m, PandaData& data, const Vector7d& q) {
  double V = 0.0;
  const KDL::Chain& chain = m.chain();
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    const KDL::RigidBodyInertia& I = chain.getSegment(s).getInertia();
    const Eigen::Isometry3d O_T_L = linkPose(m, data, q, static_cast<int>(s) + 1);
    const KDL::Vector c = I.getCOG();
    const Eigen::Vector3d c_O = O_T_L * Eigen::Vector3d(c.x(), c.y(), c.z());
    V -= I.getMass() * data.B_g.dot(c_O);
  }
  return V;
}

TEST(PandaModel, GravityMatchesPotentialEnergyGradient) {
  PandaData data(model());
  const double h = 1e-6;
  auto configurations = randomConfigurations(10, 5);
  configurations.push_back(readyPose());
  for (const Vector7d& q : configurations) {
    const Vector7d G = gravityTorques(model(), data, q);
    Vector7d G_fd;
    for (int i = 0; i < kPandaDof; ++i) {
      Vector7d qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      G_fd(i) = (potentialEnergy(model(), data, qp) - potentialEnergy(model(), data, qm)) / (2 * h);
    }
    EXPECT_LT((G - G_fd).cwiseAbs().maxCoeff(), 1e-6) << G.transpose() << "\n" << G_fd.transpose();
  }
  // Plausibility at the ready pose: joint 1 carries no gravity (vertical axis), the elbow
  // (joint 4) carries the forearm and hand, about 22 Nm; the folded arm keeps joint 2 light.
  const Vector7d G_ready = gravityTorques(model(), data, readyPose());
  EXPECT_NEAR(G_ready(0), 0.0, 1e-9);
  EXPECT_GT(G_ready(3), 15.0) << G_ready.transpose();
  EXPECT_LT(std::abs(G_ready(1)), G_ready(3)) << G_ready.transpose();
}

TEST(PandaModel, MassMatrixIsSymmetricPositiveDefiniteAndMatchesRne) {
  PandaData data(model());
  // RNE with zero gravity and velocity: tau = M(q) ddq, a different KDL path from JntToMass.
  KDL::ChainIdSolver_RNE rne(model().chain(), KDL::Vector::Zero());
  KDL::JntArray q_k(7), zero(7), ddq(7), tau(7);
  KDL::Wrenches f_ext(model().chain().getNrOfSegments(), KDL::Wrench::Zero());
  for (const Vector7d& q : randomConfigurations(10, 3)) {
    const Matrix7d M = massMatrix(model(), data, q);
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::SelfAdjointEigenSolver<Matrix7d> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-4);
    q_k.data = q;
    for (int i = 0; i < kPandaDof; ++i) {
      ddq.data.setZero();
      ddq(static_cast<unsigned>(i)) = 1.0;
      ASSERT_GE(rne.CartToJnt(q_k, zero, ddq, f_ext, tau), 0);
      EXPECT_LT((M.col(i) - tau.data).cwiseAbs().maxCoeff(), 1e-10) << "column " << i;
    }
  }
}

TEST(PandaModel, CoriolisMatchesChristoffelFromMassMatrix) {
  // C(q, dq) dq = M_dot dq - 1/2 d/dq (dq^T M dq), both terms by central differences of M.
  PandaData data(model());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  for (const Vector7d& q : randomConfigurations(5, 9)) {
    Vector7d dq;
    for (int i = 0; i < kPandaDof; ++i) {
      dq(i) = u(rng);
    }
    const Vector7d C = coriolisTorques(model(), data, q, dq);
    const Matrix7d M_dot =
        (massMatrix(model(), data, q + h * dq) - massMatrix(model(), data, q - h * dq)) / (2 * h);
    Vector7d grad;
    for (int i = 0; i < kPandaDof; ++i) {
      Vector7d qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      grad(i) = (dq.dot(massMatrix(model(), data, qp) * dq) -
                 dq.dot(massMatrix(model(), data, qm) * dq)) /
                (2 * h);
    }
    const Vector7d C_fd = M_dot * dq - 0.5 * grad;
    EXPECT_LT((C - C_fd).cwiseAbs().maxCoeff(), 1e-6) << C.transpose() << "\n" << C_fd.transpose();
  }
}

TEST(PandaModel, RobotStateIsColumnMajorAndConsistent) {
  PandaData data(model());
  const Vector7d q = randomConfigurations(1, 21).front();
  const Vector7d dq = Vector7d::LinSpaced(-0.3, 0.3);
  RobotState s;
  s.tau_J_d[2] = 4.0;
  computeRobotState(model(), data, q, dq, s);
  const Jacobian6x7 J = zeroJacobian(model(), data, q);
  const Matrix7d M = massMatrix(model(), data, q);
  const Eigen::Isometry3d T = tcpPose(model(), data, q);
  for (int c = 0; c < 7; ++c) {
    for (int r = 0; r < 6; ++r) {
      EXPECT_EQ(s.zero_jacobian[static_cast<std::size_t>(c * 6 + r)], J(r, c));
    }
    for (int r = 0; r < 7; ++r) {
      EXPECT_EQ(s.mass[static_cast<std::size_t>(c * 7 + r)], M(r, c));
    }
  }
  EXPECT_EQ(s.O_T_EE[12], T.translation().x());
  EXPECT_EQ(s.O_T_EE[13], T.translation().y());
  EXPECT_EQ(s.O_T_EE[14], T.translation().z());
  EXPECT_EQ(s.O_T_EE[15], 1.0);
  EXPECT_TRUE(isometryFromColumnMajor(s.O_T_EE).isApprox(T, 0.0));
  EXPECT_EQ(s.q[3], q(3));
  EXPECT_EQ(s.dq[6], dq(6));
  EXPECT_EQ(s.tau_J_d[2], 4.0);  // left alone
  const Vector7d C = coriolisTorques(model(), data, q, dq);
  const Vector7d G = gravityTorques(model(), data, q);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(s.coriolis[static_cast<std::size_t>(i)], C(i));
    EXPECT_EQ(s.gravity[static_cast<std::size_t>(i)], G(i));
  }
}

TEST(PandaModel, TiltedGravityIsRotatedGravity) {
  // A base turned upside down sees gravity +z: the gravity torques flip sign.
  PandaData up(model());
  PandaData down(model(), Eigen::Vector3d(0.0, 0.0, 9.81));
  const Vector7d q = readyPose();
  EXPECT_TRUE(gravityTorques(model(), up, q).isApprox(-gravityTorques(model(), down, q), 1e-12));
}

TEST(PandaModel, CollisionShapesArePrimitivesOnEveryLink) {
  const PandaModel& m = model();
  ASSERT_FALSE(m.collisionShapes().empty());
  std::vector<bool> covered(m.linkNames().size(), false);
  for (const PandaCollisionShape& s : m.collisionShapes()) {
    ASSERT_GE(s.frame, 0);
    ASSERT_LT(s.frame, static_cast<int>(m.linkNames().size()));
    EXPECT_EQ(m.linkNames()[static_cast<std::size_t>(s.frame)], s.link);
    EXPECT_GT(s.size.x(), 0.0);
    covered[static_cast<std::size_t>(s.frame)] = true;
  }
  for (const char* link :
       {"panda_link0", "panda_link1", "panda_link2", "panda_link3", "panda_link4", "panda_link5",
        "panda_link6", "panda_link7", "panda_hand"}) {
    const auto it = std::find(m.linkNames().begin(), m.linkNames().end(), link);
    ASSERT_NE(it, m.linkNames().end()) << link;
    EXPECT_TRUE(covered[static_cast<std::size_t>(it - m.linkNames().begin())]) << link;
  }
}

TEST(PandaModel, MissingFileGivesClearError) {
  const std::string msg = exceptionMessage("no/such/dir/panda.urdf");
  EXPECT_NE(msg.find("no/such/dir/panda.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
}

TEST(PandaModel, MalformedUrdfGivesClearError) {
  const std::string path = writeTempFile("panda_model_test_bad.urdf", "<robot name='x'><link");
  const std::string msg = exceptionMessage(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a valid URDF"), std::string::npos) << msg;
}

TEST(PandaModel, UrdfWithoutTheTipLinkGivesClearError) {
  const std::string path = writeTempFile(
      "panda_model_test_short.urdf",
      "<robot name='short'><link name='panda_link0'/><link name='panda_link1'/>"
      "<joint name='j1' type='revolute'><parent link='panda_link0'/><child link='panda_link1'/>"
      "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>");
  std::string msg = exceptionMessage(path);
  EXPECT_NE(msg.find("tip link 'panda_hand_tcp' not found"), std::string::npos) << msg;
  try {
    PandaModel m(path, "panda_link0", "panda_link1");
    FAIL() << "a one-joint chain must be rejected";
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("expected 7 revolute joints"), std::string::npos) << msg;
}

TEST(PandaModel, NonPhysicalInertiaIsRejected) {
  const std::string path =
      writeTempFile("panda_model_test_inertia.urdf",
                    "<robot name='bad'><link name='panda_link0'/><link name='panda_hand_tcp'>"
                    "<inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='0.1' iyz='0' "
                    "izz='0.1'/></inertial></link>"
                    "<joint name='j1' type='fixed'><parent link='panda_link0'/><child "
                    "link='panda_hand_tcp'/></joint></robot>");
  const std::string msg = exceptionMessage(path);
  EXPECT_NE(msg.find("panda_hand_tcp"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not physical"), std::string::npos) << msg;
}

}  // namespace
}  // namespace armscye
