// One update() of the Cartesian impedance and optimal stretch controllers.
//   *_Update    Google Benchmark timing over 64 cycled random states, 20 repetitions;
//               read the _median aggregate (and _max, the slowest repetition's mean).
//   *_PerCall   each call timed alone (steady_clock, ~20 ns overhead included) over 200k calls;
//               counters p50_ns, p99_ns, max_ns give the per-call distribution (worst case).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "../controllers/impedance_test_support.hpp"
#include "controllers/cartesian_impedance.hpp"
#include "controllers/optimal_stretch.hpp"

namespace {

using armscye::CartesianImpedanceConfig;
using armscye::CartesianImpedanceController;
using armscye::NullspaceProjector;
using armscye::OptimalStretchController;
using armscye::RobotState;

constexpr int kStates = 64;

struct Inputs {
  std::vector<RobotState> states;
  std::vector<Eigen::Vector3d> hands;
  Inputs() {
    armscye::test::Random r(42);
    for (int i = 0; i < kStates; ++i) {
      states.push_back(armscye::test::randomState(r));
      hands.push_back(Eigen::Vector3d(0.3, 0.0, 0.4) + r.vector3(0.1));
    }
  }
};
const Inputs& inputs() {
  static const Inputs in;
  return in;
}

CartesianImpedanceController impedance(NullspaceProjector projector) {
  CartesianImpedanceConfig c;
  c.projector = projector;
  CartesianImpedanceController ctrl(c);
  ctrl.setTarget(Eigen::Vector3d(0.4, 0.0, 0.4), Eigen::Quaterniond::Identity());
  return ctrl;
}

double maxStatistic(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

// Per-call latency distribution of `tick(i)` as counters.
template <class Tick>
void perCall(benchmark::State& state, Tick&& tick) {
  std::vector<double> ns;
  ns.reserve(200000);
  int i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(tick(i));
    const auto t1 = std::chrono::steady_clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    i = (i + 1) % kStates;
  }
  std::sort(ns.begin(), ns.end());
  state.counters["p50_ns"] = ns[ns.size() / 2];
  state.counters["p99_ns"] = ns[ns.size() * 99 / 100];
  state.counters["max_ns"] = ns.back();
}

void BM_Impedance_DynamicallyConsistent_Update(benchmark::State& state) {
  const Inputs& in = inputs();
  CartesianImpedanceController ctrl = impedance(NullspaceProjector::dynamically_consistent);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctrl.update(in.states[i], 1e-3));
    i = (i + 1) % kStates;
  }
}

void BM_Impedance_PseudoInverse_Update(benchmark::State& state) {
  const Inputs& in = inputs();
  CartesianImpedanceController ctrl = impedance(NullspaceProjector::pseudo_inverse);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctrl.update(in.states[i], 1e-3));
    i = (i + 1) % kStates;
  }
}

void BM_OptimalStretch_Update(benchmark::State& state) {
  const Inputs& in = inputs();
  OptimalStretchController ctrl;
  int i = 0;
  for (auto _ : state) {
    ctrl.setPosture(Eigen::Vector3d::Zero(), in.hands[i]);
    benchmark::DoNotOptimize(ctrl.update(in.states[i], 1e-3));
    i = (i + 1) % kStates;
  }
}

void BM_Impedance_DynamicallyConsistent_PerCall(benchmark::State& state) {
  const Inputs& in = inputs();
  CartesianImpedanceController ctrl = impedance(NullspaceProjector::dynamically_consistent);
  perCall(state, [&](int i) { return ctrl.update(in.states[i], 1e-3); });
}

void BM_OptimalStretch_PerCall(benchmark::State& state) {
  const Inputs& in = inputs();
  OptimalStretchController ctrl;
  perCall(state, [&](int i) {
    ctrl.setPosture(Eigen::Vector3d::Zero(), in.hands[i]);
    return ctrl.update(in.states[i], 1e-3);
  });
}

BENCHMARK(BM_Impedance_DynamicallyConsistent_Update)
    ->Repetitions(20)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxStatistic);
BENCHMARK(BM_Impedance_PseudoInverse_Update)
    ->Repetitions(20)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxStatistic);
BENCHMARK(BM_OptimalStretch_Update)
    ->Repetitions(20)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxStatistic);
BENCHMARK(BM_Impedance_DynamicallyConsistent_PerCall)->Iterations(200000);
BENCHMARK(BM_OptimalStretch_PerCall)->Iterations(200000);

}  // namespace

BENCHMARK_MAIN();
