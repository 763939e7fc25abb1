// One full 1 kHz tick of the bimanual scheme: estimator step, dressing-coordinate transform,
// optimal-stretch torques for robot I and impedance torques for robot D. Besides Google
// Benchmark's mean it reports the per-tick median, 99th percentile and worst case, measured
// tick by tick with a steady clock, since the worst case is what matters in a 1 kHz loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "controllers/bimanual_controller.hpp"
#include "test/controllers/impedance_test_support.hpp"

namespace {

using namespace armscye;

// A random valid state (full-rank Jacobian, SPD mass) with its end effector at p.
RobotState makeState(test::Random& rng, const Eigen::Vector3d& p) {
  RobotState s = test::randomState(rng);
  s.tau_J_d.fill(0.0);
  s.O_T_EE = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, p.x(), p.y(), p.z(), 1};
  return s;
}

void BM_ControlTick(benchmark::State& bstate) {
  test::Random rng(1);
  BimanualConfig cfg;
  ArmPosture start;
  start.p_s = {0.6, 0.4, 0.5};
  start.p_e = start.p_s + Eigen::Vector3d(0.0, -0.253, 0.0);
  start.p_h = start.p_e + Eigen::Vector3d(-0.26, -0.04, 0.0);
  RobotState I = makeState(rng, start.p_h);
  RobotState D = makeState(rng, start.p_h + Eigen::Vector3d(0, 0, 0.1));
  BimanualController ctrl(cfg, start, I);
  ctrl.setDressingTarget(toCartesianTarget(D));
  const Eigen::Vector3d dir = (start.p_h - start.p_s).normalized();
  std::vector<double> ticks_us;
  ticks_us.reserve(1 << 22);
  long k = 0;
  for (auto _ : bstate) {
    const Eigen::Vector3d p = start.p_h + 1e-6 * static_cast<double>(k % 20000) * dir;
    I.O_T_EE[12] = p.x();
    I.O_T_EE[13] = p.y();
    I.O_T_EE[14] = p.z();
    const auto t0 = std::chrono::steady_clock::now();
    const BimanualCommand cmd = ctrl.update(I, D, 1e-3);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(cmd);
    if (ticks_us.size() < ticks_us.capacity()) {
      ticks_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    ++k;
  }
  std::sort(ticks_us.begin(), ticks_us.end());
  if (!ticks_us.empty()) {
    bstate.counters["median_us"] = ticks_us[ticks_us.size() / 2];
    bstate.counters["p99_us"] = ticks_us[ticks_us.size() * 99 / 100];
    bstate.counters["p99.99_us"] = ticks_us[ticks_us.size() * 9999 / 10000];
    bstate.counters["max_us"] = ticks_us.back();
  }
}
BENCHMARK(BM_ControlTick)->MinTime(2.0);

// The same per-tick clock around an empty body: the tail this shows is the machine's (scheduler,
// interrupts, a virtual CPU), not the controller's.
void BM_ClockOnly(benchmark::State& bstate) {
  std::vector<double> ticks_us;
  ticks_us.reserve(1 << 22);
  long k = 0;
  for (auto _ : bstate) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(++k);
    const auto t1 = std::chrono::steady_clock::now();
    if (ticks_us.size() < ticks_us.capacity()) {
      ticks_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  std::sort(ticks_us.begin(), ticks_us.end());
  if (!ticks_us.empty()) {
    bstate.counters["median_us"] = ticks_us[ticks_us.size() / 2];
    bstate.counters["p99.99_us"] = ticks_us[ticks_us.size() * 9999 / 10000];
    bstate.counters["max_us"] = ticks_us.back();
  }
}
BENCHMARK(BM_ClockOnly)->Iterations(1 << 21);

void BM_EstimatorStep(benchmark::State& bstate) {
  ArmPosture start;
  start.p_e = {0.253, 0.0, 0.0};
  start.p_h = {0.2, 0.26, 0.0};
  const ArmModel m = makeArmModel(start);
  EstimatorState est = initEstimator(m, start);
  const EstimatorConfig cfg;
  long k = 0;
  for (auto _ : bstate) {
    estimateStep(m, cfg, est, start.p_h + Eigen::Vector3d(1e-6 * (k++ % 1000), 0, 0));
    benchmark::DoNotOptimize(est);
  }
}
BENCHMARK(BM_EstimatorStep);

void BM_DressingCoordinate(benchmark::State& bstate) {
  ArmPosture p;
  p.p_e = {0.253, 0.0, 0.0};
  p.p_h = {0.2, 0.26, 0.0};
  Eigen::Vector3d x(0.2, 0.1, 0.08);
  for (auto _ : bstate) {
    const DressingFrame f = makeDressingFrame(p, Eigen::Vector3d::UnitZ());
    const DressingCoordinate c = toDressingCoordinate(f, x);
    benchmark::DoNotOptimize(c);
    x.x() += 1e-9;
  }
}
BENCHMARK(BM_DressingCoordinate);

}  // namespace

BENCHMARK_MAIN();
