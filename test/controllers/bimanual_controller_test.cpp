// The full 1 kHz tick: no heap allocation inside it (counted by replacing operator new), finite
// torques, and an estimate that follows the interactive robot's end effector.
#include "controllers/bimanual_controller.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

// Counts operator new and (outside sanitizer builds) malloc, which Eigen's dynamic storage uses.
#define ARMSCYE_DEFINE_COUNTING_ALLOCATOR
#include "test/controllers/impedance_test_support.hpp"

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(BimanualController, TickAllocatesNothingAndFollowsTheHand) {
  test::Random rng(3);
  BimanualConfig cfg;
  cfg.calibration.D_T_I =
      Eigen::Translation3d(1.2, 0.0, 0.0) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ());
  const ArmPosture start = test::mannequinPosture();
  const Eigen::Vector3d hand_I = cfg.calibration.D_T_I.inverse() * start.p_h;
  RobotState I = test::restingStateAt(rng, hand_I);
  RobotState D = test::restingStateAt(rng, start.p_h + Eigen::Vector3d(0.0, 0.0, 0.1));
  BimanualController ctrl(cfg, start, I);
  ctrl.setDressingTarget(toCartesianTarget(D));

  // the hand moves outward along shoulder->hand by 2 cm over 200 ticks
  const Eigen::Vector3d dir_I =
      cfg.calibration.D_T_I.linear().transpose() * (start.p_h - start.p_s).normalized();
  const long before = g_allocations.load();
  BimanualCommand cmd;
  for (int k = 1; k <= 200; ++k) {
    const Eigen::Vector3d p = hand_I + (0.02 * k / 200.0) * dir_I;
    I.O_T_EE[12] = p.x();
    I.O_T_EE[13] = p.y();
    I.O_T_EE[14] = p.z();
    cmd = ctrl.update(I, D, 1e-3);
    I.tau_J_d = cmd.tau_I.tau_J;
    D.tau_J_d = cmd.tau_D.tau_J;
  }
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0) << "heap allocations inside the control tick";
  for (double t : cmd.tau_I.tau_J)
    EXPECT_TRUE(std::isfinite(t));
  for (double t : cmd.tau_D.tau_J)
    EXPECT_TRUE(std::isfinite(t));
  const Eigen::Vector3d hand_D = cfg.calibration.D_T_I * (hand_I + 0.02 * dir_I);
  EXPECT_LT((cmd.estimate.p_h - hand_D).norm(), 1e-4);
  EXPECT_GT(cmd.psi_estimate, 100.0 * kPi / 180.0);  // pulling outward opens the elbow
  EXPECT_TRUE(std::isfinite(cmd.gripper.s));
  EXPECT_GT(cmd.gripper.l, 0.05);
}

}  // namespace
}  // namespace armscye
