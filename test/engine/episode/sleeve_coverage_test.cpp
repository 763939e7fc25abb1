// Coverage and penetration on hand-made rings round a known arm: a circle round the upper arm at
// a known place gives the known ratios, a ring on the forearm, a tilted ring, rings that do not
// encircle the arm, and the penetration depths and their histogram.
#include "engine/episode/sleeve_coverage.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Shoulder at the origin, upper arm along -x (0.25 m), forearm bent 90 deg along -y (0.3 m).
ArmPosture bentArm() {
  ArmPosture P;
  P.p_s = {0, 0, 0};
  P.p_e = {-0.25, 0, 0};
  P.p_h = {-0.25, -0.3, 0};
  return P;
}

// A circle of radius r round `centre`, in the plane normal to `axis`.
std::vector<Eigen::Vector3d> circle(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis,
                                    double r, int n = 36) {
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d b1 = a.unitOrthogonal();
  const Eigen::Vector3d b2 = a.cross(b1);
  std::vector<Eigen::Vector3d> loop;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    loop.push_back(centre + r * (std::cos(t) * b1 + std::sin(t) * b2));
  }
  return loop;
}

TEST(SleeveCoverage, CircleRoundTheUpperArmGivesItsPlace) {
  const ArmPosture P = bentArm();
  // 0.15 m above the elbow (0.10 m below the shoulder), centred on the axis
  const SleeveCoverage c = sleeveCoverage(P, circle({-0.10, 0, 0}, {1, 0, 0}, 0.12));
  EXPECT_TRUE(c.encircles);
  EXPECT_TRUE(c.on_upper_arm);
  EXPECT_NEAR(c.from_elbow_m, 0.15, 1e-12);
  EXPECT_NEAR(c.upper_arm_ratio, 0.15 / 0.25, 1e-12);
  EXPECT_NEAR(c.whole_arm_ratio, (0.3 + 0.15) / 0.55, 1e-12);
  EXPECT_NEAR(c.seam_gap_m, 0.10, 1e-12);
  // a loose ring hanging below the axis (the gripper holds its top): the same crossing
  const SleeveCoverage h = sleeveCoverage(P, circle({-0.10, 0, -0.07}, {1, 0, 0}, 0.12));
  EXPECT_TRUE(h.encircles);
  EXPECT_NEAR(h.upper_arm_ratio, 0.6, 1e-12);
  // past the shoulder: ratio 1, the gap negative
  const SleeveCoverage p = sleeveCoverage(P, circle({0.03, 0, 0}, {1, 0, 0}, 0.12));
  EXPECT_DOUBLE_EQ(p.upper_arm_ratio, 1.0);
  EXPECT_DOUBLE_EQ(p.whole_arm_ratio, 1.0);
  EXPECT_NEAR(p.seam_gap_m, -0.03, 1e-12);
  // the ring's direction does not matter
  std::vector<Eigen::Vector3d> reversed = circle({-0.10, 0, 0}, {-1, 0, 0}, 0.12);
  EXPECT_NEAR(sleeveCoverage(P, reversed).upper_arm_ratio, 0.6, 1e-12);
}

TEST(SleeveCoverage, RingOnTheForearmCountsFromTheHand) {
  const ArmPosture P = bentArm();
  // 0.1 m up the forearm from the hand
  const SleeveCoverage c = sleeveCoverage(P, circle({-0.25, -0.2, 0}, {0, 1, 0}, 0.12));
  EXPECT_TRUE(c.encircles);
  EXPECT_FALSE(c.on_upper_arm);
  EXPECT_NEAR(c.from_elbow_m, -0.2, 1e-12);
  EXPECT_DOUBLE_EQ(c.upper_arm_ratio, 0.0);
  EXPECT_NEAR(c.whole_arm_ratio, 0.1 / 0.55, 1e-12);
  EXPECT_NEAR(c.seam_gap_m, 0.25 + 0.2, 1e-12);
  // a ring that has not reached the hand encircles nothing of the arm
  const SleeveCoverage b = sleeveCoverage(P, circle({-0.25, -0.4, 0}, {0, 1, 0}, 0.12));
  EXPECT_FALSE(b.encircles);
  EXPECT_DOUBLE_EQ(b.whole_arm_ratio, 0.0);
  EXPECT_NEAR(b.seam_gap_m, 0.55, 1e-12);
}

TEST(SleeveCoverage, TiltedRingCrossesWhereItsPlaneMeetsTheAxis) {
  const ArmPosture P = bentArm();
  // the plane through (-0.12, 0, 0) tilted 30 deg about y: the axis still crosses at x = -0.12
  const Eigen::Vector3d n(std::cos(30 * kPi / 180), 0, std::sin(30 * kPi / 180));
  const SleeveCoverage c = sleeveCoverage(P, circle({-0.12, 0, 0}, n, 0.12));
  EXPECT_TRUE(c.encircles);
  EXPECT_NEAR(c.from_elbow_m, 0.13, 1e-12);
  EXPECT_NEAR(c.W_p_crossing.x(), -0.12, 1e-12);
  // the same tilted plane with its centroid moved along the plane (down and towards the
  // elbow): the crossing stays where the plane meets the axis
  const Eigen::Vector3d along_plane = n.cross(Eigen::Vector3d::UnitY()).normalized();
  const SleeveCoverage d =
      sleeveCoverage(P, circle(Eigen::Vector3d(-0.12, 0, 0) + 0.05 * along_plane, n, 0.12));
  EXPECT_NEAR(d.from_elbow_m, 0.13, 1e-9);
  EXPECT_NEAR(d.upper_arm_ratio, 0.13 / 0.25, 1e-9);
}

TEST(SleeveCoverage, RingThatDoesNotEncircleTheArmDressesNothing) {
  const ArmPosture P = bentArm();
  // beside the upper arm: the axis crosses the plane outside the polygon
  const SleeveCoverage beside = sleeveCoverage(P, circle({-0.10, 0, -0.3}, {1, 0, 0}, 0.12));
  EXPECT_FALSE(beside.encircles);
  EXPECT_DOUBLE_EQ(beside.upper_arm_ratio, 0.0);
  EXPECT_DOUBLE_EQ(beside.whole_arm_ratio, 0.0);
  EXPECT_NEAR(beside.seam_gap_m, 0.55, 1e-12);
  // in a plane that contains the axis (the ring folded flat along the arm)
  const SleeveCoverage flat = sleeveCoverage(P, circle({-0.10, 0, 0}, {0, 0, 1}, 0.05));
  EXPECT_FALSE(flat.encircles);
  // a figure-of-eight: the two lobes wind in opposite senses round the axis, net 0
  std::vector<Eigen::Vector3d> eight;
  for (int i = 0; i < 72; ++i) {
    const double t = 2 * kPi * i / 72;
    eight.emplace_back(-0.10, 0.2 * std::sin(t), 0.1 * std::sin(2 * t));
  }
  EXPECT_FALSE(sleeveCoverage(P, eight).encircles);
  // too few points
  EXPECT_FALSE(sleeveCoverage(P, std::vector<Eigen::Vector3d>{{0, 0, 0}, {1, 0, 0}}).encircles);
}

TEST(SleeveCoverage, RingRoundTheElbowIsAtTheElbow) {
  const ArmPosture P = bentArm();
  // in the plane bisecting the 90 deg bend, through the elbow
  const Eigen::Vector3d n = Eigen::Vector3d(1, -1, 0).normalized();
  const SleeveCoverage c = sleeveCoverage(P, circle(P.p_e, n, 0.12));
  EXPECT_TRUE(c.encircles);
  EXPECT_NEAR(c.from_elbow_m, 0.0, 1e-12);
  EXPECT_NEAR(c.whole_arm_ratio, 0.3 / 0.55, 1e-12);
  EXPECT_NEAR(c.seam_gap_m, 0.25, 1e-12);
}

TEST(SleeveCoverage, IndexedRingReadsTheNodes) {
  const ArmPosture P = bentArm();
  const std::vector<Eigen::Vector3d> loop = circle({-0.10, 0, 0}, {1, 0, 0}, 0.12, 12);
  std::vector<Eigen::Vector3d> nodes(30, Eigen::Vector3d(5, 5, 5));
  std::vector<int> ring;
  for (std::size_t i = 0; i < 12; ++i) {
    nodes[2 * i + 3] = loop[i];
    ring.push_back(static_cast<int>(2 * i + 3));
  }
  std::vector<Eigen::Vector3d> scratch;
  const SleeveCoverage c = sleeveCoverage(P, nodes, ring, 0.5, scratch);
  EXPECT_NEAR(c.upper_arm_ratio, 0.6, 1e-12);
  EXPECT_EQ(scratch.size(), 12u);
}

TEST(ArmPenetration, DepthInsideEachPartAndZeroOutside) {
  const ArmPosture P = bentArm();
  // Radii of their own, so the depths below do not move with the default arm.
  ArmRadii r{.upper_arm = 0.045,
             .forearm = 0.035,
             .shoulder = 0.05,
             .elbow = 0.04,
             .hand = 0.04,
             .hand_offset = 0.0};
  EXPECT_NEAR(armPenetration(P, r, {-0.1, 0, 0.040}), 0.005, 1e-12);      // upper arm
  EXPECT_NEAR(armPenetration(P, r, {-0.25, -0.15, 0.03}), 0.005, 1e-12);  // forearm
  EXPECT_NEAR(armPenetration(P, r, {0.03, 0, 0}), 0.02, 1e-12);           // shoulder sphere
  EXPECT_NEAR(armPenetration(P, r, {-0.25, 0.0, 0.039}), 0.006, 1e-12);   // upper capsule wins
  EXPECT_DOUBLE_EQ(armPenetration(P, r, {-0.1, 0, 0.046}), 0.0);
  r.hand_offset = 0.05;  // the hand sphere beyond p_h
  EXPECT_NEAR(armPenetration(P, r, {-0.25, -0.37, 0}), 0.02, 1e-12);
}

TEST(ArmPenetration, HistogramGivesTheMaxAndTheQuantile) {
  PenetrationHistogram h;
  EXPECT_DOUBLE_EQ(h.quantile_m(0.99), 0.0);
  for (int i = 1; i <= 100; ++i)
    h.add(i * 1e-4 - 0.5e-4);  // 0.05 .. 9.95 mm, one per bin
  h.add(0.0);                  // not inside: ignored
  h.add(-1.0);
  EXPECT_EQ(h.count(), 100);
  EXPECT_NEAR(h.max_m(), 0.00995, 1e-15);
  EXPECT_NEAR(h.quantile_m(0.99), 0.0099, 1e-12);  // the 99th depth's bin's upper edge
  EXPECT_NEAR(h.quantile_m(0.5), 0.0050, 1e-12);
  EXPECT_NEAR(h.quantile_m(1.0), 0.00995, 1e-15);  // capped at the maximum
  h.add(0.2);                                      // deeper than the range: the last bin
  EXPECT_DOUBLE_EQ(h.max_m(), 0.2);
  EXPECT_DOUBLE_EQ(h.quantile_m(1.0), 0.2);
}

TEST(ArmPenetration, RecordTakesTheDeepestNode) {
  const ArmPosture P = bentArm();
  const ArmRadii r{.upper_arm = 0.045,
                   .forearm = 0.035,
                   .shoulder = 0.05,
                   .elbow = 0.04,
                   .hand = 0.04,
                   .hand_offset = 0.0};
  PenetrationHistogram h;
  const std::vector<Eigen::Vector3d> nodes = {{-0.1, 0, 0.040}, {-0.1, 0, 0.2}, {-0.1, 0, 0.044}};
  EXPECT_NEAR(recordPenetration(P, r, nodes, h), 0.005, 1e-12);
  EXPECT_EQ(h.count(), 2);
}

}  // namespace
}  // namespace armscye

namespace armscye {
namespace {

TEST(WindowedSpeed, DisplacementOverTheWindowAveragesJitterOut) {
  WindowedSpeed v(0.25, 0.01);
  EXPECT_DOUBLE_EQ(v.update(0.0, {0, 0, 0}), 0.0);
  // before the window fills: from the oldest sample
  EXPECT_NEAR(v.update(0.1, {0.001, 0, 0}), 0.01, 1e-12);
  // a point creeping at 4 mm/s with +-0.1 mm jitter from sample to sample
  double speed = 0.0;
  for (int i = 11; i <= 100; ++i) {
    const double t = 0.01 * i;
    speed = v.update(t, {0.004 * t + (i % 2 ? 1e-4 : -1e-4), 0, 0});
  }
  EXPECT_NEAR(speed, 0.004, 0.001);  // adjacent samples would say 24 mm/s
  // a second position at the same instant changes nothing
  EXPECT_DOUBLE_EQ(v.update(1.0, {5, 5, 5}), speed);
  // a point at rest
  WindowedSpeed r(0.25, 0.01);
  for (int i = 0; i <= 50; ++i)
    speed = r.update(0.01 * i, {1, 2, 3});
  EXPECT_DOUBLE_EQ(speed, 0.0);
}

TEST(SleeveCoverage, WindingNumberOfACircle) {
  std::vector<Eigen::Vector3d> ring;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * kPi * i / 24;
    ring.emplace_back(0.3, 0.1 * std::cos(a), 0.1 * std::sin(a));
  }
  EXPECT_NEAR(std::abs(windingNumber(ring, {0, 0, 0}, {1, 0, 0})), 1.0, 1e-12);
  // a ring beside the axis does not wind round it
  EXPECT_NEAR(windingNumber(ring, {0, 0.5, 0}, {1, 0, 0}), 0.0, 1e-12);
}

}  // namespace
}  // namespace armscye
