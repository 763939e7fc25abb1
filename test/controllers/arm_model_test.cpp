#include "controllers/arm_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <utility>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Arm raised forward (x forward, z up), forearm bent inwards in a horizontal plane.
ArmPosture bentPosture(double psi_deg) {
  ArmPosture p;
  p.p_s = {0.1, -0.2, 1.2};
  p.p_e = p.p_s + Eigen::Vector3d(0.253, 0.0, 0.0);
  const double bend = kPi - psi_deg * kPi / 180.0;
  p.p_h = p.p_e + 0.264 * Eigen::Vector3d(std::cos(bend), std::sin(bend), 0.0);
  return p;
}

ArmAngles randomWorkspaceAngles(std::mt19937_64& rng) {
  // Dressing workspace: psi 60..180 deg, plane within +-40 deg of the reference.
  std::uniform_real_distribution<double> a(-0.7, 0.7), b(-0.7, 0.7), phi(0.0, 2.0 * kPi / 3.0),
      g(-0.6, 0.6);
  return ArmAngles(a(rng), b(rng), phi(rng), g(rng));
}

TEST(ArmModel, InitialPostureHasZeroShoulderAnglesAndItsElbowAngle) {
  const ArmPosture p = bentPosture(100.0);
  const ArmModel m = makeArmModel(p);
  EXPECT_NEAR(m.l_upper, 0.253, 1e-12);
  EXPECT_NEAR(m.l_fore, 0.264, 1e-12);
  const ArmAngles q = inverseKinematics(m, p);
  EXPECT_NEAR(q[0], 0.0, 1e-12);
  EXPECT_NEAR(q[1], 0.0, 1e-12);
  EXPECT_NEAR(q[3], 0.0, 1e-12);
  EXPECT_NEAR(q[2], kPi - 100.0 * kPi / 180.0, 1e-12);  // flexion = bend
  EXPECT_NEAR(elbowAngle(q), 100.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(elbowAngle(p), 100.0 * kPi / 180.0, 1e-12);
}

TEST(ArmModel, ForwardInverseRoundTrip) {
  const ArmModel m = makeArmModel(bentPosture(90.0));
  std::mt19937_64 rng(7);
  for (int i = 0; i < 500; ++i) {
    const ArmAngles q = randomWorkspaceAngles(rng);
    const ArmPosture p = forwardKinematics(m, q);
    const ArmAngles q2 = inverseKinematics(m, p);
    ASSERT_LT((q2 - q).norm(), 1e-9) << "q = " << q.transpose();
    const ArmPosture p2 = forwardKinematics(m, q2);
    ASSERT_LT((p2.p_h - p.p_h).norm(), 1e-12);
    ASSERT_NEAR(upperArmLength(p), m.l_upper, 1e-12);
    ASSERT_NEAR(forearmLength(p), m.l_fore, 1e-12);
  }
}

TEST(ArmModel, JacobianMatchesFiniteDifferences) {
  const ArmModel m = makeArmModel(bentPosture(120.0));
  std::mt19937_64 rng(11);
  const double h = 1e-6;
  for (int i = 0; i < 200; ++i) {
    const ArmAngles q = randomWorkspaceAngles(rng);
    const HandJacobian J = handJacobian(m, q);
    for (int j = 0; j < 4; ++j) {
      ArmAngles qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Vector3d fd = (handPosition(m, qp) - handPosition(m, qm)) / (2.0 * h);
      ASSERT_LT((fd - J.col(j)).norm(), 1e-8) << "column " << j << " at " << q.transpose();
    }
  }
}

TEST(ArmModel, ElbowAngleFromAnglesAndPositionsAgree) {
  const ArmModel m = makeArmModel(bentPosture(75.0));
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; ++i) {
    const ArmAngles q = randomWorkspaceAngles(rng);
    ASSERT_NEAR(elbowAngle(q), elbowAngle(forwardKinematics(m, q)), 1e-9);
  }
}

TEST(ArmModel, JacobianFullRankInsideWorkspaceAndRankTwoWhenStraight) {
  const ArmModel m = makeArmModel(bentPosture(90.0));
  std::mt19937_64 rng(5);
  for (int i = 0; i < 200; ++i) {
    ArmAngles q = randomWorkspaceAngles(rng);
    q[2] = std::max(q[2], 0.2);  // psi <= ~168 deg
    Eigen::JacobiSVD<HandJacobian> svd(handJacobian(m, q));
    ASSERT_GT(svd.singularValues()[2], 1e-3) << q.transpose();
  }
  Eigen::JacobiSVD<HandJacobian> svd(handJacobian(m, ArmAngles(0.1, 0.2, 0.0, 0.0)));
  EXPECT_LT(svd.singularValues()[2], 1e-12);
  EXPECT_GT(svd.singularValues()[1], 0.1);
}

TEST(ArmModel, StraightArmHasNoNaN) {
  ArmPosture p;
  p.p_e = {0.25, 0.0, 0.0};
  p.p_h = {0.51, 0.0, 0.0};
  const ArmModel m = makeArmModel(p, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(m.R_ref.allFinite());
  EXPECT_NEAR(m.R_ref.col(2).dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-12);
  const ArmAngles q = inverseKinematics(m, p);
  EXPECT_TRUE(q.allFinite());
  EXPECT_NEAR(q.norm(), 0.0, 1e-12);
  EXPECT_NEAR(elbowAngle(p), kPi, 1e-12);
  EXPECT_NEAR(elbowAngle(q), kPi, 1e-12);
  const Eigen::Vector3d n = armPlaneNormal(p, Eigen::Vector3d(0.3, 0.0, 1.0));
  EXPECT_TRUE(n.allFinite());
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(Eigen::Vector3d::UnitX()), 0.0, 1e-12);
  EXPECT_TRUE(handJacobian(m, q).allFinite());
}

TEST(ArmModel, PlaneNormalFollowsHint) {
  const ArmPosture p = bentPosture(90.0);
  EXPECT_NEAR(armPlaneNormal(p, Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-12);
  EXPECT_NEAR(armPlaneNormal(p, -Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-12);
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Near a straight arm a few millimetres of elbow error (perpendicular to the arm plane) turn
// the measured plane by tens of degrees; the steadied plane barely moves, and lengths and psi
// are kept exactly.
TEST(ArmModel, SteadyBendPlaneDampsThePlaneSpinNearAStraightArm) {
  const Eigen::Vector3d hint = Eigen::Vector3d::UnitZ();
  const ArmPosture p0 = bentPosture(178.0);
  ArmPosture p1 = p0;
  p1.p_e += Eigen::Vector3d(0.0, 0.0, 0.003);  // 3 mm of elbow error, out of the plane
  const double raw = angleBetween(armPlaneNormal(p0, hint), armPlaneNormal(p1, hint));
  const ArmPosture s0 = steadyBendPlane(p0, hint);
  const ArmPosture s1 = steadyBendPlane(p1, hint);
  const double steady = angleBetween(armPlaneNormal(s0, hint), armPlaneNormal(s1, hint));
  EXPECT_GT(raw, 30.0 * kPi / 180.0);
  EXPECT_LT(steady, 8.0 * kPi / 180.0);
  for (const auto& [in, out] : {std::pair{p0, s0}, std::pair{p1, s1}}) {
    EXPECT_NEAR(upperArmLength(out), upperArmLength(in), 1e-12);
    EXPECT_NEAR(forearmLength(out), forearmLength(in), 1e-12);
    EXPECT_NEAR(elbowAngle(out), elbowAngle(in), 1e-9);
    EXPECT_EQ(out.p_s, in.p_s);
    EXPECT_EQ(out.p_h, in.p_h);
  }
}

TEST(ArmModel, SteadyBendPlaneLeavesABentArmAlone) {
  const Eigen::Vector3d hint = Eigen::Vector3d::UnitZ();
  for (double psi : {60.0, 100.0, 160.98, 169.0}) {
    const ArmPosture p = bentPosture(psi);
    const ArmPosture s = steadyBendPlane(p, hint);
    EXPECT_EQ(s.p_e, p.p_e) << psi;
  }
  // blend off, and an exactly straight arm (no elbow offset to rotate)
  EXPECT_EQ(steadyBendPlane(bentPosture(178.0), hint, 0.0).p_e, bentPosture(178.0).p_e);
  const ArmPosture straight = bentPosture(180.0);
  EXPECT_TRUE(steadyBendPlane(straight, hint).p_e.allFinite());
}

// Across the blend the steadied normal turns continuously from the hint's to the measured one.
TEST(ArmModel, SteadyBendPlaneIsContinuousInTheBend) {
  const Eigen::Vector3d hint = Eigen::Vector3d(0.0, 0.6, 0.8);  // not normal to the bend plane
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  for (double psi = 179.9; psi >= 165.0; psi -= 0.05) {
    const Eigen::Vector3d n = armPlaneNormal(steadyBendPlane(bentPosture(psi), hint), hint);
    if (last != Eigen::Vector3d::Zero()) {
      EXPECT_LT(angleBetween(n, last), 2.0 * kPi / 180.0) << psi;
    }
    last = n;
  }
  EXPECT_LT(angleBetween(last, armPlaneNormal(bentPosture(165.0), hint)), 1e-12);
}

TEST(ArmModel, RejectsDegeneratePosture) {
  ArmPosture p;
  p.p_h = {0.3, 0.0, 0.0};
  EXPECT_THROW(makeArmModel(p), std::invalid_argument);  // elbow on the shoulder
  p.p_e = {0.1, 0.0, 0.0};
  p.p_h.x() = std::nan("");
  EXPECT_THROW(makeArmModel(p), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
