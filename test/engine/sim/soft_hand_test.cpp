// Soft hand: equal and opposite, spring and damper signs, saturation, release, NaN safety,
// and a stable two-mass coupling at 1 kHz.
#include "engine/sim/soft_hand.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace armscye {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;

TEST(SoftHand, ZeroAtRestAndSpringPullsHandToGrasp) {
  const SoftHandConfig cfg;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.5, 0.1, 1.0);
  const SoftHandForce rest =
      softHandForce(cfg, T, Vector6::Zero(), T.translation(), Eigen::Vector3d::Zero());
  EXPECT_EQ(rest.W_f_on_hand.norm(), 0.0);
  const Eigen::Vector3d p_h = T.translation() - Eigen::Vector3d(0.01, 0.0, 0.0);
  const SoftHandForce f = softHandForce(cfg, T, Vector6::Zero(), p_h, Eigen::Vector3d::Zero());
  EXPECT_NEAR(f.W_f_on_hand.x(), cfg.stiffness * 0.01, 1e-9);  // towards the grasp point
  EXPECT_NEAR(f.stretch, 0.01, 1e-12);
  // Equal and opposite
  EXPECT_LT((f.W_f_on_hand + f.W_F_on_robot.head<3>()).norm(), 1e-12);
  EXPECT_LT(f.W_F_on_robot.tail<3>().norm(), 1e-12);  // no offset, no moment
}

TEST(SoftHand, DamperOpposesRelativeVelocityAndOffsetGivesMoment) {
  SoftHandConfig cfg;
  cfg.EE_p_hand = Eigen::Vector3d(0.0, 0.0, 0.1);
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d p_g = softHandGraspPoint(cfg, T);
  // Hand moving +y at the grasp point: the damper pulls it back (-y)
  const SoftHandForce f =
      softHandForce(cfg, T, Vector6::Zero(), p_g, Eigen::Vector3d(0.0, 0.2, 0.0));
  EXPECT_NEAR(f.W_f_on_hand.y(), -cfg.damping * 0.2, 1e-9);
  // Moment on the robot = r x f_on_robot with r = (0, 0, 0.1)
  const Eigen::Vector3d m = Eigen::Vector3d(0.0, 0.0, 0.1).cross(f.W_F_on_robot.head<3>());
  EXPECT_LT((f.W_F_on_robot.tail<3>() - m).norm(), 1e-12);
  // The TCP rotating about x moves the grasp point: w x r = (0, -0.1 w, 0)
  Vector6 tw = Vector6::Zero();
  tw(3) = 2.0;
  const SoftHandForce g = softHandForce(cfg, T, tw, p_g, Eigen::Vector3d::Zero());
  EXPECT_NEAR(g.W_f_on_hand.y(), cfg.damping * (-0.2), 1e-9);
}

TEST(SoftHand, SaturatesReleasesAndSurvivesNan) {
  const SoftHandConfig cfg;
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const SoftHandForce big =
      softHandForce(cfg, T, Vector6::Zero(), Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(big.saturated);
  EXPECT_NEAR(big.W_f_on_hand.norm(), cfg.max_force, 1e-9);
  EXPECT_TRUE(big.released);  // 0.2 m > release_stretch
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const SoftHandForce bad =
      softHandForce(cfg, T, Vector6::Zero(), Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(bad.finite);
  EXPECT_TRUE(bad.W_f_on_hand.allFinite());
  EXPECT_TRUE(bad.W_F_on_robot.allFinite());
  SoftHandConfig neg;
  neg.stiffness = -1.0;
  EXPECT_THROW(validate(neg), std::invalid_argument);
}

// Two point masses (robot 3 kg, hand 1 kg) joined only by the soft hand, explicit 1 kHz:
// momentum is conserved and the stretch decays (the damper dissipates).
TEST(SoftHand, TwoMassCouplingIsStableAndConservesMomentum) {
  const SoftHandConfig cfg;
  const double dt = 1e-3, m_r = 3.0, m_h = 1.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_r = Eigen::Vector3d::Zero(), p_h(0.03, 0.0, 0.0), v_h(0.0, 0.1, 0.0);
  const Eigen::Vector3d momentum0 = m_r * v_r + m_h * v_h;
  double stretch0 = 0.0, stretch_end = 0.0;
  for (int i = 0; i < 2000; ++i) {
    Vector6 tw = Vector6::Zero();
    tw.head<3>() = v_r;
    const SoftHandForce f = softHandForce(cfg, T, tw, p_h, v_h);
    if (i == 0)
      stretch0 = f.stretch;
    stretch_end = f.stretch;
    v_r += dt / m_r * f.W_F_on_robot.head<3>();
    v_h += dt / m_h * f.W_f_on_hand;
    T.translation() += dt * v_r;
    p_h += dt * v_h;
  }
  EXPECT_LT((m_r * v_r + m_h * v_h - momentum0).norm(), 1e-12);
  EXPECT_LT(stretch_end, 0.05 * stretch0);
}

}  // namespace
}  // namespace armscye
