// Bare cloth cost: one simulated second of a sleeve pulled along a static straight arm by the
// gripper at the armscye (ring from the hand towards the elbow at 0.15 m/s), classic Bullet at
// ClothWorldConfig's dt. One iteration = one simulated second, so the iteration time is the wall
// time per simulated second (the scene budget is 0.2 s on one core).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <tuple>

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

// What the solver settings do to the material. Bullet's classic cloth corrects positions per
// step and per iteration, so its stretch, bending and friction are not constants of the
// material: this measures them. Args: cloth steps per second, position iterations, then the long
// rigid sleeve's stretch, bend and friction x 100 (the preset: 90, 50, 50). Counters, not times,
// are the result:
//   hang_elongation_pct: held by its whole armscye ring, hanging cuff-down for 2 s:
//     (ring-to-cuff distance) / (rest length) - 1;
//   droop_mm: held by the ring with the axis horizontal for 2 s: how far the cuff centroid sank;
//   drag_per_weight: draped on a horizontal arm for 1 s, then the ring pulled along the arm at
//     0.1 m/s for 1 s: the mean pull over the last 0.5 s over the sleeve's weight (an effective
//     friction coefficient, with the stretch resistance in it).
// The rows after the default are materials matched to the default's three responses at other
// settings (README, "What the twin finds"); 300 and 250 Hz cannot be matched with kLST <= 1.
void BM_MaterialResponse(benchmark::State& state) {
  const double dt = 1.0 / static_cast<double>(state.range(0));
  armscye::ClothWorldConfig cfg;
  cfg.dt = dt;
  cfg.piterations = static_cast<int>(state.range(1));
  armscye::SleeveParams params = armscye::sleeveParams(GarmentPreset::kLongRigidSleeve);
  params.target_nodes = 1000;
  const armscye::GarmentMesh mesh = armscye::makeSleeve(params, "long_rigid_sleeve");
  armscye::GarmentMaterial material = armscye::materialPreset(GarmentPreset::kLongRigidSleeve);
  material.stretch = static_cast<double>(state.range(2)) / 100.0;
  material.bend = static_cast<double>(state.range(3)) / 100.0;
  material.friction = static_cast<double>(state.range(4)) / 100.0;
  const int n = static_cast<int>(mesh.vertices.size());
  const std::vector<int>& ring = mesh.armscye();
  std::vector<int> cuff;
  for (const auto& loop : armscye::boundaryLoops(n, mesh.triangles, mesh.name)) {
    if (std::find(loop.begin(), loop.end(), ring.front()) == loop.end()) {
      cuff = loop;
    }
  }
  const auto mean_of = [](const std::vector<Eigen::Vector3d>& x, const std::vector<int>& idx) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : idx) {
      c += x[static_cast<std::size_t>(i)];
    }
    return Eigen::Vector3d(c / static_cast<double>(idx.size()));
  };
  const int per_second = static_cast<int>(std::lround(1.0 / dt));
  // Held by the ring (gripper at the origin, every node in reach) for 2 s: the ring-to-cuff
  // vector at rest and at the end, and the cuff centroid at the end.
  const auto hold = [&](const Eigen::Isometry3d& W_T_garment) {
    ClothWorld world(mesh, material, W_T_garment, cfg);
    world.setGripperPose(Eigen::Isometry3d::Identity());
    world.grasp(1.0);
    const Eigen::Vector3d rest =
        mean_of(world.nodePositions(), ring) - mean_of(world.nodePositions(), cuff);
    for (int i = 0; i < 2 * per_second; ++i) {
      world.step();
    }
    if (world.failed()) {
      state.SkipWithError(world.failureReason().c_str());
    }
    const Eigen::Vector3d cuff_end = mean_of(world.nodePositions(), cuff);
    return std::make_tuple(rest, Eigen::Vector3d(mean_of(world.nodePositions(), ring) - cuff_end),
                           cuff_end);
  };
  double elongation = 0.0;
  double droop = 0.0;
  double drag = 0.0;
  for (auto _ : state) {
    {  // hanging: garment +x -> world -z, ring in the plane z = 0
      Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
      W_T_garment.linear() =
          Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
      const auto [rest, end, cuff_end] = hold(W_T_garment);
      elongation = end.z() / rest.norm() - 1.0;
    }
    {  // cantilever: axis along +x
      const auto [rest, end, cuff_end] = hold(Eigen::Isometry3d::Identity());
      droop = -cuff_end.z();
    }
    {  // drag along a horizontal arm
      Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
      W_T_garment.translation() = Eigen::Vector3d(0.03, 0.0, 0.0);
      ClothWorld world(mesh, material, W_T_garment, cfg);
      ArmPosture arm;
      arm.p_s = Eigen::Vector3d(0.0, 0.0, 0.0);
      arm.p_e = Eigen::Vector3d(0.253, 0.0, 0.0);
      arm.p_h = Eigen::Vector3d(0.517, 0.0, 0.0);
      world.setArmPosture(arm);
      for (int i = 0; i < per_second; ++i) {
        world.step();
      }
      Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
      W_T_grip.translation() = mean_of(world.nodePositions(), ring);
      world.setGripperPose(W_T_grip);
      world.grasp(1.0);  // the whole ring
      double sum = 0.0;
      int count = 0;
      for (int i = 0; i < per_second; ++i) {
        W_T_grip.translation().x() += 0.1 * dt;
        world.setGripperPose(W_T_grip);
        const armscye::ClothStepReport r = world.step();
        if (i >= per_second / 2) {
          sum += r.W_f_pull.norm();
          ++count;
        }
      }
      drag = sum / count / (world.totalMass() * 9.81);
      if (world.failed()) {
        state.SkipWithError(world.failureReason().c_str());
      }
    }
  }
  state.counters["hang_elongation_pct"] = 100.0 * elongation;
  state.counters["droop_mm"] = 1e3 * droop;
  state.counters["drag_per_weight"] = drag;
}
BENCHMARK(BM_MaterialResponse)
    ->ArgNames({"hz", "it", "stretch", "bend", "friction"})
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
