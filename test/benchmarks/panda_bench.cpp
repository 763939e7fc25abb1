// Cost of one simulated Panda at 1 kHz: one PandaSim::step (rate and torque limits, J^T F,
// implicit friction, LDLT solve, symplectic Euler, joint limits) followed by the state refresh
// the next tick reads (KDL FK, Jacobian, M, C, G). Also the state refresh alone and one tick
// with the Cartesian impedance controller in the loop. Repetitions report median and max.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "controllers/cartesian_impedance.hpp"
#include "engine/sim/panda_model.hpp"
#include "engine/sim/panda_sim.hpp"

namespace {

using armscye::PandaModel;
using armscye::PandaSim;
using armscye::Vector6d;
using armscye::Vector7d;

std::shared_ptr<const PandaModel> model() {
  static const auto m = std::make_shared<const PandaModel>();
  return m;
}

double maxOf(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

// A moving robot (non-zero dq) so the Coriolis and friction terms do real work.
armscye::Torques wiggle(int k) {
  armscye::Torques t;
  for (int i = 0; i < 7; ++i) {
    t.tau_J[static_cast<std::size_t>(i)] = ((k / 200 + i) % 2 == 0 ? 0.5 : -0.5);
  }
  return t;
}

void BM_PandaStep(benchmark::State& state) {
  PandaSim sim(model());
  Vector6d F = Vector6d::Zero();
  F(2) = -2.0;
  int k = 0;
  for (auto _ : state) {
    sim.step(wiggle(k++), F);
    benchmark::DoNotOptimize(sim.readState());
    if (k % 2000 == 0) {
      sim.reset(armscye::pandaReadyPosture());
    }
  }
}
BENCHMARK(BM_PandaStep)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxOf);

void BM_PandaStateRefresh(benchmark::State& state) {
  armscye::PandaData data(*model());
  armscye::RobotState s;
  const Vector7d q = armscye::pandaReadyPosture();
  const Vector7d dq = Vector7d::Constant(0.1);
  for (auto _ : state) {
    armscye::computeRobotState(*model(), data, q, dq, s);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_PandaStateRefresh)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxOf);

void BM_PandaStepWithImpedance(benchmark::State& state) {
  PandaSim sim(model());
  armscye::CartesianImpedanceController controller;
  controller.setTarget(armscye::toCartesianTarget(sim.readState()));
  for (auto _ : state) {
    sim.step(controller.update(sim.readState(), sim.config().dt));
    benchmark::DoNotOptimize(sim.readState());
  }
}
BENCHMARK(BM_PandaStepWithImpedance)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", maxOf);

}  // namespace

BENCHMARK_MAIN();
