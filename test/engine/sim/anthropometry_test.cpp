#include "engine/sim/anthropometry.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace armscye {
namespace {

TEST(Anthropometry, PresetsMatchTableThree) {
  const ArmBodyConfig m = armPreset(ArmPreset::mannequin);
  EXPECT_DOUBLE_EQ(m.l_fore, 0.264);
  EXPECT_DOUBLE_EQ(m.l_upper, 0.253);
  const ArmBodyConfig h1 = armPreset(ArmPreset::human1);
  EXPECT_DOUBLE_EQ(h1.l_fore, 0.305);
  EXPECT_DOUBLE_EQ(h1.l_upper, 0.296);
  const ArmBodyConfig h2 = armPreset(ArmPreset::human2);
  EXPECT_DOUBLE_EQ(h2.l_fore, 0.275);
  EXPECT_DOUBLE_EQ(h2.l_upper, 0.263);
  // the paper's forearm/upper-arm ratios, truncated to two decimals
  EXPECT_NEAR(m.l_fore / m.l_upper, 1.04, 0.01);
  EXPECT_NEAR(h1.l_fore / h1.l_upper, 1.03, 0.01);
  EXPECT_NEAR(h2.l_fore / h2.l_upper, 1.04, 0.01);
  EXPECT_EQ(armPresetFromName("human2"), ArmPreset::human2);
  EXPECT_THROW(armPresetFromName("human3"), std::invalid_argument);
}

TEST(Anthropometry, DeLevaMassesAndCentres) {
  ArmBodyConfig c = armPreset(ArmPreset::human1);
  c.body_mass = 80.0;
  const ArmBody b = computeArmBody(c);
  EXPECT_NEAR(b.upper_arm.mass, 0.0271 * 80.0, 1e-12);
  EXPECT_NEAR(b.forearm.mass, 0.0162 * 80.0, 1e-12);
  EXPECT_NEAR(b.hand.mass, 0.0061 * 80.0, 1e-12);
  EXPECT_NEAR(armMass(b), (0.0271 + 0.0162 + 0.0061) * 80.0, 1e-12);
  EXPECT_NEAR(b.upper_arm.com.x(), 0.5772 * 0.296, 1e-12);
  EXPECT_NEAR(b.forearm.com.x(), 0.4574 * 0.305, 1e-12);
  EXPECT_DOUBLE_EQ(b.upper_arm.com.y(), 0.0);

  c.sex = Sex::female;
  const ArmBody f = computeArmBody(c);
  EXPECT_NEAR(f.upper_arm.mass, 0.0255 * 80.0, 1e-12);
  EXPECT_LT(armMass(f), armMass(b));
}

TEST(Anthropometry, InertiaIsPhysical) {
  const ArmBody b = computeArmBody(ArmBodyConfig{});
  for (const SegmentInertial* s : {&b.upper_arm, &b.forearm, &b.hand}) {
    const Eigen::Vector3d I = s->I_com.diagonal();
    EXPECT_TRUE((I.array() > 0.0).all());
    // a slender segment turns most easily about its long axis (x)
    EXPECT_LT(I.x(), I.y());
    EXPECT_LT(I.x(), I.z());
    // triangle inequality of principal moments
    EXPECT_LE(I.y(), I.x() + I.z());
    EXPECT_LE(I.z(), I.x() + I.y());
  }
  // I = m (r L)^2 with de Leva's sagittal radius for the upper arm
  const double L = b.upper_arm.length;
  EXPECT_NEAR(b.upper_arm.I_com(1, 1), b.upper_arm.mass * (0.285 * L) * (0.285 * L), 1e-15);
}

TEST(Anthropometry, RejectsBadInput) {
  ArmBodyConfig c;
  c.l_upper = 0.0;
  EXPECT_THROW(computeArmBody(c), std::invalid_argument);
  c = ArmBodyConfig{};
  c.body_mass = -1.0;
  EXPECT_THROW(computeArmBody(c), std::invalid_argument);
  c = ArmBodyConfig{};
  c.radii.forearm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(computeArmBody(c), std::invalid_argument);
  c = ArmBodyConfig{};
  c.radii.hand_offset = -0.01;
  EXPECT_THROW(computeArmBody(c), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
