#include "controllers/tpgmm_policy.hpp"

#include <gtest/gtest.h>

#include "test/controllers/synthetic_demos.hpp"

namespace armscye {
namespace {

using testing::syntheticDemo;
using testing::syntheticDemos;

const TpGmmTrainingResult& trained() {
  static const TpGmmTrainingResult r = [] {
    TpGmmTrainingConfig c;
    c.k_min = 4;
    c.k_max = 8;
    return trainTpGmmPolicy(syntheticDemos(100), c);
  }();
  return r;
}

TEST(TpGmmPolicy, FramesFollowTheArm) {
  const ArmPosture p = testing::planarPosture(2.0);
  const std::vector<TaskFrame> f = dressingTaskFrames(p, Eigen::Vector3d::UnitZ());
  ASSERT_EQ(f.size(), 3u);
  EXPECT_LT((f[0].b.tail(3) - p.p_s).norm(), 1e-12);
  EXPECT_LT((f[1].b.tail(3) - p.p_e).norm(), 1e-12);
  EXPECT_LT((f[2].b.tail(3) - p.p_h).norm(), 1e-12);
  for (const TaskFrame& t : f) {
    const Eigen::Matrix3d R = t.A.bottomRightCorner(3, 3);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR(R.col(2).z(), 1.0, 1e-12);  // arm-plane normal towards +z
    EXPECT_EQ(t.A(0, 0), 1.0);
  }
  EXPECT_LT((f[1].A.block(1, 1, 3, 1) - (p.p_h - p.p_e).normalized()).norm(), 1e-12);
}

TEST(TpGmmPolicy, ReproducesATrainingDemonstration) {
  const TpGmmTrainingResult& r = trained();
  ASSERT_EQ(r.errors.size(), 4u);
  for (const ReconstructionError& e : r.errors) {
    // The baseline is coarser than the dressing coordinate (a few cm at the elbow), as in the
    // paper; the bound still catches a broken fit or fusion (tens of cm).
    EXPECT_LT(e.rms, 0.025) << e.name;
    EXPECT_LT(e.max, 0.07) << e.name;
  }
  EXPECT_NEAR(r.model.params.duration, 5.0, 1e-12);
}

TEST(TpGmmPolicy, AdaptsWhenTheArmMoves) {
  TpGmmPolicy policy(trained().model);
  const Demonstration d = syntheticDemo(130.0 * M_PI / 180.0, 100);
  // A rigid motion of the whole arm moves the reproduced path with it, exactly.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(0.1, -0.3, 0.05);
  ArmPosture moved;
  moved.p_s = R * d.posture.p_s + t;
  moved.p_e = R * d.posture.p_e + t;
  moved.p_h = R * d.posture.p_h + t;
  for (double tau : {0.0, 0.3, 0.7, 1.0}) {
    const Eigen::Vector3d a = policy.positionAt(d.posture, tau);
    EXPECT_LT((policy.positionAt(moved, tau) - (R * a + t)).norm(), 1e-9) << tau;
  }
  // An unseen elbow angle: the path starts near the new hand's demonstration start and ends
  // near its end (the hand and shoulder frames carry the ends).
  const Demonstration u = syntheticDemo(120.0 * M_PI / 180.0, 100);
  EXPECT_LT((policy.positionAt(u.posture, 0.0) - u.x.front()).norm(), 0.02);
  EXPECT_LT((policy.positionAt(u.posture, 1.0) - u.x.back()).norm(), 0.02);
}

TEST(TpGmmPolicy, StepRunsOnTimeAndHoldsOrientation) {
  TpGmmPolicy policy(trained().model);
  const Demonstration d = syntheticDemo(110.0 * M_PI / 180.0, 100);
  PolicyInput in;
  in.posture_estimate = d.posture;
  in.t = 2.0;
  in.dt = 0.01;
  in.x_gripper = d.x.front();
  in.q_gripper = d.q.front();
  policy.reset(in);
  PolicyOutput out;
  int ticks = 0;
  while (!out.converged && ticks < 1000) {
    in.t += in.dt;
    out = policy.step(in);
    ASSERT_TRUE(out.x_target.allFinite());
    ++ticks;
  }
  EXPECT_NEAR(ticks, 500, 1);  // duration 5 s at 10 ms
  EXPECT_LT((out.x_target - d.x.back()).norm(), 0.03);
  EXPECT_LT(out.q_target.angularDistance(d.q.front()), 1e-12);
}

TEST(TpGmmPolicy, RejectsBadModels) {
  TpGmmPolicyModel m = trained().model;
  m.params.duration = 0.0;
  EXPECT_THROW(TpGmmPolicy{m}, std::invalid_argument);
  m = trained().model;
  m.model.frames.pop_back();
  EXPECT_THROW(TpGmmPolicy{m}, std::invalid_argument);
  EXPECT_THROW(trainTpGmmPolicy({}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
