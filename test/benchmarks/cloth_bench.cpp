// Bare cloth cost: one simulated second of a sleeve pulled along a static straight arm by the
// gripper at the armscye (ring from the hand towards the elbow at 0.15 m/s), classic Bullet at
// ClothWorldConfig's dt. One iteration = one simulated second, so the iteration time is the wall
// time per simulated second (the scene budget is 0.2 s on one core).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "engine/cloth_world.hpp"

namespace {

using armscye::ArmPosture;
using armscye::ClothWorld;
using armscye::GarmentPreset;

struct Scene {
  std::unique_ptr<ClothWorld> world;
  Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
};

Scene makeScene(int nodes, double dt, int piterations, double bend) {
  armscye::SleeveParams params = armscye::sleeveParams(GarmentPreset::kLongRigidSleeve);
  params.target_nodes = nodes;
  const armscye::GarmentMesh mesh = armscye::makeSleeve(params, "long_rigid_sleeve");
  armscye::GarmentMaterial material = armscye::materialPreset(GarmentPreset::kLongRigidSleeve);
  material.bend = bend;
  armscye::ClothWorldConfig cfg;
  cfg.dt = dt;
  cfg.piterations = piterations;
  // Armscye ring around the hand, the sleeve beyond it (hand already in the opening).
  Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
  W_T_garment.translation() = Eigen::Vector3d(0.5, 0.0, 0.0);
  Scene s;
  s.world = std::make_unique<ClothWorld>(mesh, material, W_T_garment, cfg);
  ArmPosture arm;
  arm.p_s = Eigen::Vector3d(0.0, 0.0, 0.0);
  arm.p_e = Eigen::Vector3d(0.253, 0.0, 0.0);
  arm.p_h = Eigen::Vector3d(0.517, 0.0, 0.0);
  s.world->setArmPosture(arm);
  s.W_T_grip.translation() = Eigen::Vector3d(0.5, 0.0, params.r_armscye + params.flange_width);
  s.world->setGripperPose(s.W_T_grip);
  s.world->grasp(0.05);
  return s;
}

// Args: target nodes, cloth steps per second, position iterations, bend stiffness x 100.
void BM_ClothPullAlongArm(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const double dt = 1.0 / static_cast<double>(state.range(1));
  const int piterations = static_cast<int>(state.range(2));
  const double bend = static_cast<double>(state.range(3)) / 100.0;
  const int steps = static_cast<int>(std::lround(1.0 / dt));
  double penetration = 0.0;
  double pull = 0.0;
  double real_nodes = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    Scene s = makeScene(nodes, dt, piterations, bend);
    real_nodes = static_cast<double>(s.world->nodePositions().size());
    state.ResumeTiming();
    for (int i = 0; i < steps; ++i) {
      s.W_T_grip.translation().x() -= 0.15 * dt;
      s.world->setGripperPose(s.W_T_grip);
      const armscye::ClothStepReport r = s.world->step();
      pull = std::max(pull, r.pull_filtered);
    }
    state.PauseTiming();
    penetration = std::max(penetration, s.world->maxArmPenetration());
    if (s.world->failed()) {
      state.SkipWithError(s.world->failureReason().c_str());
    }
    state.ResumeTiming();
  }
  state.counters["nodes"] = real_nodes;
  state.counters["max_penetration_mm"] = penetration * 1e3;
  state.counters["max_pull_N"] = pull;
}
BENCHMARK(BM_ClothPullAlongArm)
    ->Args({1500, 400, 10, 50})
    ->Args({1000, 400, 10, 50})
    ->Args({2000, 400, 10, 50})
    ->Args({1500, 400, 10, 0})
    ->Args({1500, 240, 10, 50})
    ->Args({1500, 480, 10, 50})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
