#include "controllers/dressing_policy.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test/controllers/synthetic_demos.hpp"

namespace {
std::atomic<long> g_allocations{0};
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop
#include "test/nothrow_new.hpp"

namespace armscye {
namespace {

using testing::syntheticDemo;
using testing::syntheticDemos;

DressingTrainingConfig trainingConfig() {
  DressingTrainingConfig c;
  c.k_max = 8;
  c.fit.seed = 3;
  return c;
}

const DressingTrainingResult& trained() {
  static const DressingTrainingResult r =
      trainDressingCoordinatePolicy(syntheticDemos(), trainingConfig());
  return r;
}

PolicyInput startInput(const Demonstration& d) {
  PolicyInput in;
  in.posture_estimate = d.posture;
  in.dt = 0.01;
  in.x_gripper = d.x.front();
  in.q_gripper = d.q.front();
  return in;
}

TEST(DressingPolicy, SamplesRecoverTheKnownDeltas) {
  const double psi = 2.0;
  const Demonstration d = syntheticDemo(psi, 50);
  const Eigen::MatrixXd s = dressingCoordinateSamples(d, {});
  ASSERT_EQ(s.rows(), 50);
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    const double si = static_cast<double>(i) / 49.0;
    EXPECT_NEAR(s(i, 0), si, 1e-9);
    EXPECT_NEAR(s(i, 1), psi, 1e-9);
    EXPECT_NEAR(s(i, 2), testing::lTruth(si) - testing::lTruth(0.0), 1e-9);
    EXPECT_NEAR(s(i, 3), testing::dthetaTruth(si, psi), 1e-9);
    EXPECT_NEAR(s(i, 4), testing::dzTruth(si), 1e-9);
  }
}

TEST(DressingPolicy, TrainingReconstructsTheDemonstrations) {
  const DressingTrainingResult& r = trained();
  ASSERT_EQ(r.errors.size(), 4u);
  for (const ReconstructionError& e : r.errors) {
    EXPECT_LT(e.rms, 0.002) << e.name;
    EXPECT_LT(e.max, 0.005) << e.name;
  }
  EXPECT_GE(r.model.delta_l.numComponents(), 2);
  ASSERT_TRUE(r.model.dz.has_value());
}

TEST(DressingPolicy, ConvergesToTheShoulderOnAnUnseenPosture) {
  const double psi = 120.0 * M_PI / 180.0;
  const Demonstration truth = syntheticDemo(psi);
  DressingCoordinatePolicy policy(trained().model);
  PolicyInput in = startInput(truth);
  policy.reset(in);
  EXPECT_NEAR(policy.start().s, 0.0, 1e-9);
  const DressingFrame f = makeDressingFrame(truth.posture, Eigen::Vector3d::UnitZ());
  PolicyOutput out;
  double s_prev = -1.0;
  double worst = 0.0;
  int ticks = 0;
  for (; ticks < 2000 && !out.converged; ++ticks) {
    in.t += in.dt;
    out = policy.step(in);
    ASSERT_TRUE(out.x_target.allFinite());
    EXPECT_GT(out.s, s_prev);
    s_prev = out.s;
    // Compare with the ground-truth path at the same progress.
    const Eigen::Vector3d x_true = fromDressingCoordinate(
        f, {out.s, testing::lTruth(out.s), testing::kTheta0 + testing::dthetaTruth(out.s, psi)});
    worst = std::max(worst, (out.x_target - x_true).norm());
  }
  EXPECT_TRUE(out.converged);
  EXPECT_NEAR(out.s, 1.0, 1e-3);
  EXPECT_EQ(ticks, 500);  // c = 0.2 / s * 0.01 s = 0.002 per tick, from s = 0 to 1
  EXPECT_LT(worst, 0.005);
  // Orientation: q0 Rz(dz) with dz -> 0.5 at s = 1.
  EXPECT_NEAR(twistAboutZ(truth.q.front(), out.q_target), 0.5, 0.03);
}

// Demonstrations carried over the shoulder (s to 1.3 and 1.4) teach the goal: s_target is the
// largest of their ends, and the policy runs on past the shoulder joint, along the upper arm's axis
// continued, with the learned offsets. Without s_target_from_demos the configured goal stays.
TEST(DressingPolicy, GoalComesFromTheDemonstrationsEnds) {
  std::vector<Demonstration> demos;
  for (double deg : {90.0, 110.0, 130.0, 150.0})
    demos.push_back(syntheticDemo(deg * M_PI / 180.0, 200, 5.0, deg < 120.0 ? 1.3 : 1.4));
  const DressingTrainingResult r = trainDressingCoordinatePolicy(demos, trainingConfig());
  EXPECT_NEAR(r.model.params.s_target, 1.4, 1e-12);
  DressingTrainingConfig fixed = trainingConfig();
  fixed.s_target_from_demos = false;
  fixed.k_max = 2;
  EXPECT_DOUBLE_EQ(trainDressingCoordinatePolicy(demos, fixed).model.params.s_target, 1.0);

  const Demonstration truth = syntheticDemo(120.0 * M_PI / 180.0, 200, 5.0, 1.4);
  DressingCoordinatePolicy policy(r.model);
  PolicyInput in = startInput(truth);
  policy.reset(in);
  PolicyOutput out;
  for (int ticks = 0; ticks < 2000 && !out.converged; ++ticks) {
    in.t += in.dt;
    out = policy.step(in);
  }
  ASSERT_TRUE(out.converged);
  EXPECT_NEAR(out.s, 1.4, 1e-3);
  // The end lies past the shoulder joint: beyond p_s along the upper arm's direction.
  const DressingFrame f = makeDressingFrame(truth.posture, Eigen::Vector3d::UnitZ());
  const DressingCoordinate c = toDressingCoordinate(f, out.x_target);
  EXPECT_NEAR(c.s, 1.4, 1e-6);
  EXPECT_GT((out.x_target - truth.posture.p_s).dot(f.e_upper), 0.1);
  EXPECT_LT((out.x_target - truth.x.back()).norm(), 0.01);
}

TEST(DressingPolicy, DistanceStaysWithinTheBound) {
  DressingCoordinateModel m = trained().model;
  m.params.l_max = 0.11;
  m.params.l_min = 0.095;
  DressingCoordinatePolicy policy(m);
  const Demonstration d = syntheticDemo(1.9);
  PolicyInput in = startInput(d);
  policy.reset(in);
  const DressingFrame f = makeDressingFrame(d.posture, Eigen::Vector3d::UnitZ());
  double l_hi = 0.0;
  for (int i = 0; i < 150; ++i) {
    const PolicyOutput out = policy.step(in);
    const double l = toDressingCoordinate(f, out.x_target).l;
    EXPECT_LE(l, 0.11 + 1e-9);
    EXPECT_GE(l, 0.095 - 1e-9);
    l_hi = std::max(l_hi, l);
  }
  EXPECT_GT(l_hi, 0.109);  // the bound was active (the demonstrations reach l = 0.13)
}

TEST(DressingPolicy, StepDoesNotAllocateAndIsDeterministic) {
  DressingCoordinatePolicy a(trained().model);
  DressingCoordinatePolicy b(trained().model);
  const Demonstration d = syntheticDemo(2.2);
  PolicyInput in = startInput(d);
  a.reset(in);
  b.reset(in);
  const long before = g_allocations.load();
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  for (int i = 0; i < 50; ++i) {
    in.posture_estimate.p_h.y() += 1e-4;  // the estimate moves: the curve is rebuilt each tick
    last = a.step(in).x_target;
  }
  EXPECT_EQ(g_allocations.load(), before);
  in = startInput(d);
  Eigen::Vector3d other = Eigen::Vector3d::Zero();
  for (int i = 0; i < 50; ++i) {
    in.posture_estimate.p_h.y() += 1e-4;
    other = b.step(in).x_target;
  }
  EXPECT_EQ(last, other);
}

TEST(DressingPolicy, StepBeforeResetStartsFromThatInput) {
  DressingCoordinatePolicy p(trained().model);
  const Demonstration d = syntheticDemo(2.0);
  const PolicyOutput out = p.step(startInput(d));
  EXPECT_NEAR(out.s, 0.002, 1e-9);
  EXPECT_LT((out.x_target - d.x.front()).norm(), 0.01);
}

TEST(DressingPolicy, RejectsBadModels) {
  DressingCoordinateModel m = trained().model;
  m.params.l_min = 0.3;
  EXPECT_THROW(DressingCoordinatePolicy{m}, std::invalid_argument);
  m = trained().model;
  m.params.progress_rate = 0.0;
  EXPECT_THROW(DressingCoordinatePolicy{m}, std::invalid_argument);
  m = trained().model;
  m.delta_l.means = m.delta_l.means.leftCols(2).eval();
  for (auto& c : m.delta_l.covariances)
    c = c.topLeftCorner(2, 2).eval();
  EXPECT_THROW(DressingCoordinatePolicy{m}, std::invalid_argument);
  EXPECT_THROW(trainDressingCoordinatePolicy({}, trainingConfig()), std::invalid_argument);
  Demonstration one = syntheticDemo(2.0, 1);
  EXPECT_THROW(trainDressingCoordinatePolicy({one}, trainingConfig()), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
