// The learning environment's core without Python: the external-target policy (pure, no physics)
// and one EnvCore step on a short episode.
#include "tools/python/env_core.hpp"

#include <cmath>
#include <limits>
#include <memory>

#include <gtest/gtest.h>

#include "engine/studies/experiment_support.hpp"

namespace armscye::python {
namespace {

ArmPosture bentArm() {
  const double a = 80.0 * 3.14159265358979323846 / 180.0;
  return {Eigen::Vector3d::Zero(),
          {0.25, 0.0, 0.0},
          {0.25 + 0.26 * std::cos(a), 0.26 * std::sin(a), 0.0}};
}

PolicyInput input(const ArmPosture& p, double t) {
  PolicyInput in;
  in.posture_estimate = p;
  in.t = t;
  in.x_gripper = p.p_h + Eigen::Vector3d(0.0, 0.0, 0.1);
  return in;
}

TEST(ExternalTargetPolicy, HoldsTheCommandAndConvergesOnTime) {
  auto cmd = std::make_shared<ExternalCommand>();
  cmd->converge_after_s = 2.0;
  ExternalTargetPolicy policy(cmd);
  const PolicyInput start = input(bentArm(), 1.0);
  policy.reset(start);
  EXPECT_EQ(cmd->x_target, start.x_gripper);  // the target starts at the gripper
  cmd->x_target += Eigen::Vector3d(0.01, 0.0, 0.0);
  const PolicyOutput o = policy.step(input(bentArm(), 2.5));
  EXPECT_EQ(o.x_target, cmd->x_target);
  EXPECT_FALSE(o.converged);
  EXPECT_TRUE(policy.step(input(bentArm(), 3.0)).converged);
  // a look-ahead copy sees the same command
  cmd->x_target.z() += 0.02;
  EXPECT_EQ(policy.clone()->step(input(bentArm(), 2.5)).x_target, cmd->x_target);
}

TEST(ExternalTargetPolicy, DressingCoordinateTargetFollowsTheEstimate) {
  auto cmd = std::make_shared<ExternalCommand>();
  cmd->mode = ActionMode::dressing_coordinate;
  ExternalTargetPolicy policy(cmd);
  const ArmPosture p = bentArm();
  policy.reset(input(p, 0.0));
  // the start coordinate maps back onto the gripper
  EXPECT_LT((policy.step(input(p, 0.0)).x_target - input(p, 0.0).x_gripper).norm(), 1e-9);
  // the same coordinate on a moved arm moves with it
  ArmPosture moved = p;
  const Eigen::Vector3d shift(0.0, 0.05, 0.0);
  moved.p_s += shift;
  moved.p_e += shift;
  moved.p_h += shift;
  EXPECT_LT((policy.step(input(moved, 0.1)).x_target - (input(p, 0.0).x_gripper + shift)).norm(),
            1e-9);
}

TEST(EnvCore, StepMovesTheTargetByTheClippedAction) {
  Scenario sc = loadScenario(sourceTreePath("assets/scenarios/default.yaml"));
  sc.limits.duration_s = 0.6;
  EnvConfig config;
  config.control_hz = 20.0;
  EnvCore env(sc, config);
  EXPECT_EQ(env.ticksPerStep(), 50);
  EXPECT_NEAR(env.episode().scene().time(), sc.limits.start_delay_s, 2e-3);
  const Eigen::Vector3d x0 = env.command().x_target;
  const EnvStep s = env.step({1.0, 0.0, -0.005});
  EXPECT_LT((env.command().x_target - x0 - Eigen::Vector3d(0.02, 0.0, -0.005)).norm(), 1e-12);
  EXPECT_TRUE(std::isfinite(s.reward));
  EXPECT_EQ(env.observation().size(), static_cast<Eigen::Index>(env.observationNames().size()));
  EXPECT_THROW(actionModeFromName("joint"), std::invalid_argument);
  EnvConfig bad = config;
  bad.control_hz = 5000.0;
  EXPECT_THROW(EnvCore(sc, bad), std::invalid_argument);
}

TEST(EnvCore, NonFiniteActionsAndBadCountsThrowBeforeAnythingMoves) {
  Scenario sc = loadScenario(sourceTreePath("assets/scenarios/default.yaml"));
  sc.limits.duration_s = 0.6;
  EnvCore env(sc, EnvConfig{});
  const Eigen::Vector3d x0 = env.command().x_target;
  const double t0 = env.episode().scene().time();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(std::nan(""), 0.0, 0.0),
                                   Eigen::Vector3d(0.0, inf, 0.0), Eigen::Vector3d(0.0, 0.0, -inf)})
    EXPECT_THROW(env.step(a), std::invalid_argument);
  EXPECT_EQ(env.command().x_target, x0);  // not taken as a zero step either: no tick ran
  EXPECT_EQ(env.episode().scene().time(), t0);
  EXPECT_THROW(env.runSteps(-1, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(env.runSteps(2, Eigen::Vector3d(std::nan(""), 0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(env.reset(-2), std::invalid_argument);
  EXPECT_EQ(env.episode().scene().time(), t0);
}

}  // namespace
}  // namespace armscye::python
