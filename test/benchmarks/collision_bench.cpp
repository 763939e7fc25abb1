// Cost of the FCL arm checks and of one human-arm tick.
// Run with --benchmark_repetitions=10 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/sim/collision.hpp"
#include "engine/sim/human_arm.hpp"

namespace {

using namespace armscye;

ArmPosture bentArm() {
  ArmPosture p;
  p.p_e = {0.25, 0.0, 0.0};
  p.p_h = {0.25, 0.26, 0.0};
  return p;
}

// A dressing-like sweep: the gripper, fingers down, travels 6 cm above the arm from the hand
// to the shoulder while turning by 90 deg about the vertical.
std::vector<Eigen::Isometry3d> sweep(int n) {
  std::vector<Eigen::Isometry3d> poses;
  const ArmPosture arm = bentArm();
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    const Eigen::Vector3d p = s < 0.5
                                  ? Eigen::Vector3d(arm.p_h + 2 * s * (arm.p_e - arm.p_h))
                                  : Eigen::Vector3d(arm.p_e + (2 * s - 1) * (arm.p_s - arm.p_e));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(0.5 * std::numbers::pi * s, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = p + Eigen::Vector3d(0.0, 0.0, 0.11);
    poses.push_back(T);
  }
  return poses;
}

void BM_ContinuousCheck100Poses(benchmark::State& state) {
  const auto gripper = pandaGripperPrimitives(0.04);
  const auto poses = sweep(100);
  std::size_t queries = 0;
  for (auto _ : state) {
    const TrajectoryCheck r = checkTrajectory(bentArm(), ArmRadii{}, gripper, poses);
    benchmark::DoNotOptimize(r.collides);
    queries = r.distance_queries;
  }
  state.counters["pose_queries"] = static_cast<double>(queries);
}
BENCHMARK(BM_ContinuousCheck100Poses)->Unit(benchmark::kMicrosecond);

void BM_DistanceQuery(benchmark::State& state) {
  const auto gripper = pandaGripperPrimitives(0.04);
  const auto poses = sweep(100);
  for (auto _ : state) {
    const Clearance c = clearance(bentArm(), ArmRadii{}, gripper, poses[50]);
    benchmark::DoNotOptimize(c.distance);
  }
}
BENCHMARK(BM_DistanceQuery)->Unit(benchmark::kMicrosecond);

void BM_MinimumClearance100Poses(benchmark::State& state) {
  const auto gripper = pandaGripperPrimitives(0.04);
  const auto poses = sweep(100);
  for (auto _ : state) {
    const Clearance c = minimumClearance(bentArm(), ArmRadii{}, gripper, poses);
    benchmark::DoNotOptimize(c.distance);
  }
}
BENCHMARK(BM_MinimumClearance100Poses)->Unit(benchmark::kMicrosecond);

void BM_HumanArmStep(benchmark::State& state) {
  ArmPosture p;
  p.p_s = {0.0, 0.0, 1.3};
  p.p_e = p.p_s + Eigen::Vector3d(0.253, 0.0, 0.0);
  p.p_h = p.p_e + Eigen::Vector3d(0.0, 0.264, 0.0);
  const ArmModel kin = makeArmModel(p);
  const HumanArmModel model = makeHumanArmModel(kin, inverseKinematics(kin, p));
  HumanArmState s = makeHumanArmState(model);
  HumanArmInput in;
  in.W_f_hand = 10.0 * (p.p_h - p.p_s).normalized();
  const std::vector<PointForce> cloth{
      {ArmSegment::forearm, p.p_e + Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0.0, 0.0, -0.5)}};
  in.segment_forces = cloth;
  for (auto _ : state) {
    stepHumanArm(model, s, in);
    benchmark::DoNotOptimize(s.q.data());
    if (s.t > 5.0)
      s = makeHumanArmState(model);  // keep the pose in the working range
  }
}
BENCHMARK(BM_HumanArmStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
