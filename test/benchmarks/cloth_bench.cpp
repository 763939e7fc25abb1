// Bare cloth cost: one simulated second of a sleeve pulled along a static straight arm by the
// gripper at the armscye (ring from the hand towards the elbow at 0.15 m/s), classic Bullet at
// ClothWorldConfig's dt. One iteration = one simulated second, so the iteration time is the wall
// time per simulated second (the scene budget is 0.2 s on one core).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "engine/sim/cloth_world.hpp"
#include "engine/sim/material_response.hpp"

namespace {

using armscye::ArmPosture;
using armscye::ClothWorld;
using armscye::GarmentPreset;

struct Scene {
  std::unique_ptr<ClothWorld> world;
  Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
};

Scene makeScene(int nodes, double dt, int piterations, double bend, double rigidity = 0.0) {
  armscye::SleeveParams params = armscye::sleeveParams(GarmentPreset::long_rigid_sleeve);
  params.target_nodes = nodes;
  const armscye::GarmentMesh mesh = armscye::makeSleeve(params, "long_rigid_sleeve");
  armscye::GarmentMaterial material = armscye::materialPreset(GarmentPreset::long_rigid_sleeve);
  material.bend = bend;
  material.bending_rigidity = rigidity;  // plate bending (cloth_bending.hpp); 0 = none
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
  s.W_T_grip.translation() = Eigen::Vector3d(0.5, 0.0, params.r_armscye + params.body_width);
  s.world->setGripperPose(s.W_T_grip);
  s.world->grasp(0.05);
  return s;
}

// Args: target nodes, cloth steps per second, position iterations, bend stiffness x 100, and
// plate bending's B in 0.1 uN m (cloth_bending.hpp; 0 = none).
void BM_ClothPullAlongArm(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const double dt = 1.0 / static_cast<double>(state.range(1));
  const int piterations = static_cast<int>(state.range(2));
  const double bend = static_cast<double>(state.range(3)) / 100.0;
  const double rigidity = static_cast<double>(state.range(4)) * 1e-7;
  const int steps = static_cast<int>(std::lround(1.0 / dt));
  double penetration = 0.0;
  double pull = 0.0;
  double real_nodes = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    Scene s = makeScene(nodes, dt, piterations, bend, rigidity);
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
    ->Args({1250, 1600, 5, 2, 0})   // the default setting; bend 0.02 (the long rigid preset 0.0156)
    ->Args({1250, 400, 10, 11, 0})  // the former ones
    ->Args({4000, 400, 30, 100, 0})
    ->Args({1250, 400, 10, 0, 230})  // plate bending instead (materials_plate.yaml's long rigid)
    ->Args({4000, 400, 30, 0, 177})
    ->Args({1500, 400, 10, 50, 0})
    ->Args({1000, 400, 10, 50, 0})
    ->Args({2000, 400, 10, 50, 0})
    ->Args({1500, 400, 10, 0, 0})
    ->Args({1500, 240, 10, 50, 0})
    ->Args({1500, 480, 10, 50, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

// What the solver settings do to the material (engine/sim/material_response.hpp: hang elongation,
// cantilever droop, drag per weight of the long rigid sleeve, 1000 nodes). Args: cloth steps per
// second, position iterations, then stretch, bend and friction x 100 (the preset: 90, 50, 50).
// Counters, not times, are the result. The rows after the default's are materials matched to
// the default's responses at other settings by hand (README, "What the twin finds"); 300 and
// 250 Hz cannot be matched with kLST <= 1.
void BM_MaterialResponse(benchmark::State& state) {
  armscye::ClothWorldConfig cfg;
  cfg.dt = 1.0 / static_cast<double>(state.range(0));
  cfg.piterations = static_cast<int>(state.range(1));
  armscye::SleeveParams params = armscye::sleeveParams(GarmentPreset::long_rigid_sleeve);
  params.target_nodes = 1000;
  const armscye::GarmentMesh mesh = armscye::makeSleeve(params, "long_rigid_sleeve");
  armscye::GarmentMaterial material = armscye::materialPreset(GarmentPreset::long_rigid_sleeve);
  material.stretch = static_cast<double>(state.range(2)) / 100.0;
  material.bend = static_cast<double>(state.range(3)) / 100.0;
  // Coulomb friction on skin, static = kinetic (the former kDF argument's successor).
  material.mu_static = static_cast<double>(state.range(4)) / 100.0;
  material.mu_kinetic = material.mu_static;
  armscye::MaterialResponse r;
  for (auto _ : state) {
    r = armscye::measureMaterialResponse(mesh, material, cfg);
  }
  state.counters["hang_elongation_pct"] = 100.0 * r.hang_elongation;
  state.counters["droop_mm"] = 1e3 * r.droop_m;
  state.counters["drag_per_weight"] = r.drag_per_weight;
}
BENCHMARK(BM_MaterialResponse)
    ->ArgNames({"hz", "it", "stretch", "bend", "mu"})
    ->Args({400, 10, 90, 50, 50})  // the default
    ->Args({1000, 10, 90, 50, 50})
    ->Args({400, 20, 90, 50, 50})
    ->Args({400, 6, 90, 50, 50})
    ->Args({300, 8, 90, 50, 50})
    ->Args({250, 10, 90, 50, 50})
    ->Args({1000, 10, 60, 1, 15})  // matched to the default
    ->Args({400, 20, 80, 20, 25})
    ->Args({400, 6, 100, 100, 50})
    ->Args({300, 8, 100, 100, 50})
    ->Args({250, 10, 100, 100, 50})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
