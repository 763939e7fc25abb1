#include "controllers/dressing_coordinate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

ArmPosture posture(double psi_deg) {
  ArmPosture p;
  p.p_s = {0.0, 0.0, 1.3};
  p.p_e = p.p_s + Eigen::Vector3d(0.253, 0.0, 0.0);
  const double bend = kPi - psi_deg * kPi / 180.0;
  p.p_h = p.p_e + 0.264 * Eigen::Vector3d(std::cos(bend), std::sin(bend), 0.0);
  return p;
}

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

TEST(DressingCoordinate, EndpointsAndLength) {
  for (double psi : {60.0, 90.0, 135.0, 180.0}) {
    const DressingFrame f = makeDressingFrame(posture(psi), kUp);
    const auto at_hand = toDressingCoordinate(f, f.posture.p_h);
    const auto at_shoulder = toDressingCoordinate(f, f.posture.p_s);
    EXPECT_NEAR(at_hand.s, 0.0, 1e-12) << psi;
    EXPECT_NEAR(at_shoulder.s, 1.0, 1e-12) << psi;
    EXPECT_NEAR(at_hand.l, 0.0, 1e-12);
    EXPECT_LE(f.length, 0.253 + 0.264 + 1e-12);  // the fillet shortens the corner
    EXPECT_TRUE(std::isfinite(f.length));
  }
  const DressingFrame straight = makeDressingFrame(posture(180.0), kUp);
  EXPECT_NEAR(straight.length, 0.517, 1e-12);
  EXPECT_NEAR(straight.arc_angle, 0.0, 1e-12);
}

TEST(DressingCoordinate, CurveIsContinuousAndMonotonic) {
  for (double psi : {60.0, 80.0, 106.0, 150.0, 179.0, 180.0}) {
    const DressingFrame f = makeDressingFrame(posture(psi), kUp);
    Eigen::Vector3d prev = curvePoint(f, 0.0);
    double prev_s = 0.0;
    const int n = 2000;
    for (int i = 1; i <= n; ++i) {
      const double s = static_cast<double>(i) / n;
      const Eigen::Vector3d x = curvePoint(f, s);
      // arc-length parametrisation: each step covers length / n
      ASSERT_NEAR((x - prev).norm(), f.length / n, 1e-9) << "psi " << psi << " s " << s;
      const auto c = toDressingCoordinate(f, x);
      ASSERT_NEAR(c.l, 0.0, 1e-9);
      ASSERT_GT(c.s, prev_s - 1e-12);
      ASSERT_NEAR(c.s, s, 1e-9);
      prev = x;
      prev_s = c.s;
    }
  }
}

TEST(DressingCoordinate, RoundTripNearTheArm) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> psi_d(60.0, 180.0), s_d(-0.1, 1.1), l_d(0.0, 0.12),
      th_d(-kPi, kPi), tilt(-0.3, 0.3);
  double worst = 0.0;
  for (int i = 0; i < 4000; ++i) {
    ArmPosture p = posture(psi_d(rng));
    // tilt the arm plane so the test is not axis aligned
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    p.p_e = p.p_s + R * (p.p_e - p.p_s);
    p.p_h = p.p_s + R * (p.p_h - p.p_s);
    const DressingFrame f = makeDressingFrame(p, kUp);
    // points near the arm: a random coordinate, mapped out, then x -> (s,l,theta) -> x
    const Eigen::Vector3d x = fromDressingCoordinate(f, {s_d(rng), l_d(rng), th_d(rng)});
    const DressingCoordinate c = toDressingCoordinate(f, x);
    const Eigen::Vector3d x2 = fromDressingCoordinate(f, c);
    worst = std::max(worst, (x2 - x).norm());
    ASSERT_LT((x2 - x).norm(), 1e-9) << "psi " << f.psi << " s " << c.s << " l " << c.l;
  }
  RecordProperty("worst_round_trip_m", std::to_string(worst));
}

TEST(DressingCoordinate, ThetaDoesNotWrapAboveTheArm) {
  // v points towards the body (here +z = "up" is taken as the body side, so "above the arm"
  // in the paper's sense is -z): a path that stays on the far side sweeps theta through 0.
  const DressingFrame f = makeDressingFrame(posture(90.0), kUp);
  double prev = 0.0;
  bool first = true;
  for (int i = 0; i <= 200; ++i) {
    const double s = i / 200.0;
    Eigen::Vector3d t;
    const Eigen::Vector3d xc = curvePoint(f, s, &t);
    // a point 8 cm from the curve on the far side, swinging sideways by +-60 deg
    const double swing = (kPi / 3.0) * std::sin(6.0 * s);
    const Eigen::Vector3d w = t.cross(f.v);
    const Eigen::Vector3d x = xc - 0.08 * (std::cos(swing) * f.v + std::sin(swing) * w);
    const auto c = toDressingCoordinate(f, x);
    EXPECT_NEAR(c.theta, swing, 1e-9);
    if (!first) {
      EXPECT_LT(std::abs(c.theta - prev), 0.2);  // no jump by 2 pi
    }
    prev = c.theta;
    first = false;
  }
}

TEST(DressingCoordinate, ElbowArcProgressIsWhereTheCurveReachesTheTransitionPoints) {
  for (double psi : {60.0, 90.0, 135.0, 170.0}) {
    const DressingFrame f = makeDressingFrame(posture(psi), kUp);
    const ElbowArcProgress arc = elbowArcProgress(f);
    EXPECT_NEAR(arc.s_begin, toDressingCoordinate(f, f.p_he).s, 1e-9) << psi;
    EXPECT_NEAR(arc.s_end, toDressingCoordinate(f, f.p_es).s, 1e-9) << psi;
    EXPECT_LT(arc.s_begin, arc.s_end) << psi;
    EXPECT_NEAR(arc.middle(), 0.5 * (arc.s_begin + arc.s_end), 1e-15);
  }
  EXPECT_DOUBLE_EQ(elbowArcProgress(DressingFrame{}).s_begin, 0.5);  // no curve
}

TEST(DressingCoordinate, ElbowRegionUsesTheArcCentre) {
  const DressingFrame f = makeDressingFrame(posture(90.0), kUp);
  // A point straight outside the elbow on the bisector maps to the middle of the arc.
  const Eigen::Vector3d b_out = (f.posture.p_e - f.c).normalized();
  const Eigen::Vector3d x = f.posture.p_e + 0.05 * b_out;
  CurveSegment seg;
  const auto c = toDressingCoordinate(f, x, &seg);
  EXPECT_EQ(seg, CurveSegment::elbow);
  EXPECT_NEAR(c.s, (f.d1 + 0.5 * f.r * f.arc_angle) / f.length, 1e-12);
  EXPECT_NEAR(c.l, (x - f.c).norm() - f.r, 1e-12);
  // The arc centre is the horn-torus centre: |c - p_he| = |c - p_es| = r.
  EXPECT_NEAR((f.c - f.p_he).norm(), f.r, 1e-12);
  EXPECT_NEAR((f.c - f.p_es).norm(), f.r, 1e-12);
  EXPECT_NEAR((f.c - f.p_he).dot(f.e_fore), 0.0, 1e-12);
}

TEST(DressingCoordinate, ProgressDynamics) {
  EXPECT_DOUBLE_EQ(progressStep(0.2, 1.0, 0.01), 0.21);
  EXPECT_DOUBLE_EQ(progressStep(0.995, 1.0, 0.01), 1.0);
  EXPECT_DOUBLE_EQ(progressStep(0.5, 0.4, 0.01), 0.4);  // min(c, s_target - s)
  double s = 0.0;
  for (int i = 0; i < 200; ++i) {
    s = progressStep(s, 1.0, 0.01);
  }
  EXPECT_DOUBLE_EQ(s, 1.0);
}

}  // namespace
}  // namespace armscye
