#include "engine/sim/human_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(HumanMotion, DefaultsMeanNoMotion) {
  const ShoulderMotionConfig still;
  const ElbowTorqueConfig none;
  EXPECT_FALSE(shoulderMoves(still));
  EXPECT_FALSE(elbowTorqueActs(none));
  for (double t : {0.0, 0.5, 3.0, 100.0}) {
    const ShoulderKinematics k = shoulderKinematics(still, t);
    EXPECT_EQ(k.W_d, Eigen::Vector3d::Zero());
    EXPECT_EQ(k.W_v, Eigen::Vector3d::Zero());
    EXPECT_EQ(k.W_a, Eigen::Vector3d::Zero());
    EXPECT_EQ(elbowTorque(none, t), 0.0);
  }
}

// The ramp: still before, the full displacement after, half way at its middle, and velocity and
// acceleration the derivatives of the displacement (central differences).
TEST(HumanMotion, RampIsMinimumJerkWithConsistentDerivatives) {
  ShoulderMotionConfig c;
  c.W_ramp = {0.06, -0.01, 0.02};
  c.ramp_start_s = 1.0;
  c.ramp_duration_s = 2.0;
  EXPECT_TRUE(shoulderMoves(c));
  EXPECT_EQ(shoulderKinematics(c, 0.999).W_d, Eigen::Vector3d::Zero());
  EXPECT_EQ(shoulderKinematics(c, 3.0).W_d, c.W_ramp);
  EXPECT_EQ(shoulderKinematics(c, 10.0).W_v, Eigen::Vector3d::Zero());
  EXPECT_NEAR((shoulderKinematics(c, 2.0).W_d - 0.5 * c.W_ramp).norm(), 0.0, 1e-15);
  // peak speed of a minimum-jerk ramp: 15/8 D / T at the middle
  EXPECT_NEAR(shoulderKinematics(c, 2.0).W_v.norm(), 15.0 / 8.0 * c.W_ramp.norm() / 2.0, 1e-12);
  const double h = 1e-5;
  for (double t : {1.1, 1.5, 2.3, 2.9}) {
    const ShoulderKinematics k = shoulderKinematics(c, t);
    const Eigen::Vector3d v =
        (shoulderKinematics(c, t + h).W_d - shoulderKinematics(c, t - h).W_d) / (2 * h);
    const Eigen::Vector3d a =
        (shoulderKinematics(c, t + h).W_v - shoulderKinematics(c, t - h).W_v) / (2 * h);
    EXPECT_NEAR((k.W_v - v).norm(), 0.0, 1e-8) << t;
    EXPECT_NEAR((k.W_a - a).norm(), 0.0, 1e-6) << t;
  }
}

TEST(HumanMotion, SwayIsASineFromItsStart) {
  ShoulderMotionConfig c;
  c.W_sway_amplitude = {0.0, 0.02, 0.0};
  c.sway_period_s = 4.0;
  c.sway_start_s = 0.5;
  EXPECT_EQ(shoulderKinematics(c, 0.4).W_d, Eigen::Vector3d::Zero());
  EXPECT_NEAR(shoulderKinematics(c, 1.5).W_d.y(), 0.02, 1e-15);   // a quarter period in
  EXPECT_NEAR(shoulderKinematics(c, 3.5).W_d.y(), -0.02, 1e-15);  // three quarters
  EXPECT_NEAR(shoulderKinematics(c, 0.5).W_v.y(), 0.02 * 2 * kPi / 4.0, 1e-15);
  EXPECT_NEAR(shoulderKinematics(c, 1.5).W_a.y(), -0.02 * std::pow(2 * kPi / 4.0, 2), 1e-15);
}

TEST(HumanMotion, ElbowTorqueRampsHoldsAndFalls) {
  ElbowTorqueConfig c;
  c.torque_Nm = -3.0;
  c.start_s = 1.0;
  c.ramp_s = 0.5;
  EXPECT_EQ(elbowTorque(c, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(elbowTorque(c, 1.25), -1.5);
  EXPECT_EQ(elbowTorque(c, 1.5), -3.0);
  EXPECT_EQ(elbowTorque(c, 1000.0), -3.0);  // held to the end by default
  c.hold_s = 2.0;
  EXPECT_EQ(elbowTorque(c, 3.4), -3.0);
  EXPECT_DOUBLE_EQ(elbowTorque(c, 3.75), -1.5);
  EXPECT_EQ(elbowTorque(c, 4.0), 0.0);
  EXPECT_EQ(elbowTorque(c, 9.0), 0.0);
}

TEST(HumanMotion, BadValuesAreNamed) {
  ShoulderMotionConfig s;
  s.ramp_duration_s = 0.0;
  EXPECT_THROW(validateShoulderMotion(s), std::invalid_argument);
  s = {};
  s.W_sway_amplitude.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validateShoulderMotion(s), std::invalid_argument);
  s = {};
  s.ramp_start_s = -1.0;
  try {
    validateShoulderMotion(s);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ramp_start_s"), std::string::npos);
  }
  ElbowTorqueConfig e;
  e.ramp_s = -0.1;
  EXPECT_THROW(validateElbowTorque(e), std::invalid_argument);
  e = {};
  e.hold_s = -1.0;
  EXPECT_THROW(validateElbowTorque(e), std::invalid_argument);
  EXPECT_NO_THROW(validateShoulderMotion({}));
  EXPECT_NO_THROW(validateElbowTorque({}));
}

}  // namespace
}  // namespace armscye
