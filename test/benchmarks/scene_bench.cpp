// One simulated second of the default dressing scene: both Pandas under BimanualController
// (robot I holding the compliant arm, robot D's impedance target pulled along the forearm
// towards the elbow at 0.15 m/s), the long rigid sleeve (~1000 nodes) at the cloth's own dt.
// One iteration = one simulated second, so the iteration time is the wall time per simulated
// second; the bare cloth (same mesh, material, solver settings and gripper path, static arm)
// runs alongside so the overhead of robots, arm and coupling is visible, once with the default
// exact arm contacts (sdf:0) and once with Bullet's sparse SDF (sdf:1). Both run at the default
// cloth setting (rate:1600, it:5) and at the former one (rate:400, it:10), for the cost of the
// change. BM_CouplingError runs the scene once multi-rate (the cloth at its own step) and once
// single-rate (cloth 1 ms) and reports their differences after 0.5 s as counters.
// BM_StockBulletCloth is the fixed reference the rows are judged against: the same cloth in
// stock Bullet (its own solver and soft-rigid collision); it must never change (see there).
#include <benchmark/benchmark.h>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "controllers/bimanual_controller.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace {

using namespace armscye;

constexpr double kPullSpeed = 0.15;  // [m/s] D's target along p_h -> p_e

struct Run {
  std::unique_ptr<DressingScene> scene;
  std::unique_ptr<BimanualController> ctrl;
  CartesianTarget start_D;
  Eigen::Vector3d dir_D = Eigen::Vector3d::Zero();
};

Run makeRun(const DressingSceneConfig& c) {
  Run r;
  r.scene = std::make_unique<DressingScene>(c);
  BimanualConfig bc;
  bc.calibration = r.scene->model().calibration;
  r.ctrl = std::make_unique<BimanualController>(bc, r.scene->initialPostureD(), r.scene->stateI());
  r.start_D = toCartesianTarget(r.scene->stateD());
  const ArmPosture P = r.scene->initialPostureD();
  r.dir_D = (P.p_e - P.p_h).normalized();
  return r;
}

// Ticks for `seconds`; the dressing target moves along the forearm (policy stand-in).
void advance(Run& r, double seconds, double* max_pull) {
  const double dt = r.scene->model().config.dt;
  const long long n = std::llround(seconds / dt);
  for (long long i = 0; i < n; ++i) {
    CartesianTarget t = r.start_D;
    t.position += kPullSpeed * r.scene->time() * r.dir_D;
    r.ctrl->setDressingTarget(t);
    const SceneTickReport rep =
        r.scene->tick([&](const RobotState& s_I, const RobotState& s_D, double h) {
          const BimanualCommand cmd = r.ctrl->update(s_I, s_D, h);
          return SceneCommand{cmd.tau_I, cmd.tau_D};
        });
    if (max_pull != nullptr)
      *max_pull = std::max(*max_pull, rep.cloth.pull_filtered);
    if (!rep.ok)
      break;
  }
}

// The cloth's steps per second and iterations from the benchmark's arguments `first`, `first + 1`.
void setCloth(DressingSceneConfig& c, const benchmark::State& state, int first) {
  c.cloth.dt = 1.0 / static_cast<double>(state.range(first));
  c.cloth.piterations = static_cast<int>(state.range(first + 1));
}

void BM_SceneOneSecond(benchmark::State& state) {
  DressingSceneConfig c;
  setCloth(c, state, 0);
  double nodes = 0.0, pull = 0.0, psi = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    Run r = makeRun(c);
    nodes = static_cast<double>(r.scene->cloth()->nodePositions().size());
    state.ResumeTiming();
    advance(r, 1.0, &pull);
    state.PauseTiming();
    if (r.scene->failed())
      state.SkipWithError(r.scene->failureReason().c_str());
    psi = r.scene->elbowAngle() * 180.0 / 3.141592653589793;
    state.ResumeTiming();
  }
  state.counters["nodes"] = nodes;
  state.counters["max_pull_N"] = pull;
  state.counters["psi_end_deg"] = psi;
}
BENCHMARK(BM_SceneOneSecond)
    ->ArgNames({"rate", "it"})
    ->Args({1600, 5})
    ->Args({400, 10})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3)
    ->Repetitions(3);

// Everything but the cloth: robots, controller, arm and soft hand for one simulated second.
void BM_SceneWithoutCloth(benchmark::State& state) {
  DressingSceneConfig c;
  c.with_cloth = false;
  for (auto _ : state) {
    state.PauseTiming();
    Run r = makeRun(c);
    state.ResumeTiming();
    advance(r, 1.0, nullptr);
  }
}
BENCHMARK(BM_SceneWithoutCloth)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3)
    ->Repetitions(3);

// The bare cloth at the scene's settings: the same garment, placement, grasp and gripper path.
void BM_BareClothOneSecond(benchmark::State& state) {
  DressingSceneConfig c;
  c.cloth.arm_contact = state.range(0) == 0 ? ArmContact::exact : ArmContact::sparse_sdf;
  setCloth(c, state, 1);
  for (auto _ : state) {
    state.PauseTiming();
    Run r = makeRun(c);  // only for the identical placement
    const SceneModel& m = r.scene->model();
    SleeveParams params = sleeveParams(c.garment);
    params.target_nodes = c.target_nodes;
    const GarmentMesh mesh = makeSleeve(params, garmentPresetName(c.garment));
    auto world = std::make_unique<ClothWorld>(mesh, c.material, m.W_T_garment, c.cloth,
                                              c.arm_body.radii, c.grasp);
    world->setArmPosture(m.W_posture0);
    Eigen::Isometry3d W_T_grip = r.scene->robotD().tcpPoseW();
    world->setGripperPose(W_T_grip);
    world->grasp(c.grasp_radius);
    const Eigen::Vector3d W_dir = (m.W_posture0.p_e - m.W_posture0.p_h).normalized();
    const Eigen::Vector3d start = W_T_grip.translation();
    const int steps = static_cast<int>(std::lround(1.0 / c.cloth.dt));
    state.ResumeTiming();
    for (int i = 0; i < steps; ++i) {
      W_T_grip.translation() = start + kPullSpeed * (i + 1) * c.cloth.dt * W_dir;
      world->setGripperPose(W_T_grip);
      world->step();
    }
    state.PauseTiming();
    if (world->failed())
      state.SkipWithError(world->failureReason().c_str());
    state.ResumeTiming();
  }
}
BENCHMARK(BM_BareClothOneSecond)
    ->ArgNames({"sdf", "rate", "it"})
    ->Args({0, 1600, 5})
    ->Args({1, 1600, 5})
    ->Args({0, 400, 10})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3)
    ->Repetitions(3);

// ---------------------------------------------------------------------------------------------
// BM_StockBulletCloth: the fixed reference. FROZEN: never change this benchmark (its mesh, links,
// settings, shapes, path or loop), so that its row measures the machine, not the twin; the
// scene's rows are judged against it. It is the default scene's cloth as a user of stock Bullet
// would build it: the same placed sleeve (the scene's mesh and node positions after placement),
// the same links (every mesh edge at the material's stretch; one bending link across each
// interior edge at its bend), mass spread by area, damping, margin and contact hardness, in a
// plain btSoftRigidDynamicsWorld with Bullet's own solver (piterations position sweeps of links
// and contacts) and its own soft-rigid collision (SDF_RS, sparse SDF at the twin's 10 mm voxel;
// Bullet's 0.25 m default tunnels) against the body as static rigid bodies: the arm's capsules
// and spheres and the torso's box and capsule at the scene's placement. The held nodes (the
// scene's grasp) have zero inverse mass and are moved kinematically along the benchmark's
// gripper path. No twin code runs in the timed loop: one stepSimulation per step.
struct StockCloth {
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  btSoftBody* cloth = nullptr;
  std::vector<int> held;
  std::vector<btVector3> held_start;
  ~StockCloth() {
    for (auto& b : bodies)
      world.removeRigidBody(b.get());
    if (cloth != nullptr) {
      world.removeSoftBody(cloth);
      delete cloth;
    }
  }
};

btVector3 bt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

// A static body of `shape` at W_p, its x axis along W_x (capsules lie along x).
void addBody(StockCloth& s, std::unique_ptr<btCollisionShape> shape, const Eigen::Vector3d& W_p,
             const Eigen::Vector3d& W_x) {
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), W_x).toRotationMatrix();
  btTransform T;
  T.setOrigin(bt(W_p));
  T.setBasis(btMatrix3x3(static_cast<btScalar>(R(0, 0)), static_cast<btScalar>(R(0, 1)),
                         static_cast<btScalar>(R(0, 2)), static_cast<btScalar>(R(1, 0)),
                         static_cast<btScalar>(R(1, 1)), static_cast<btScalar>(R(1, 2)),
                         static_cast<btScalar>(R(2, 0)), static_cast<btScalar>(R(2, 1)),
                         static_cast<btScalar>(R(2, 2))));
  shape->setMargin(0);
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape.get());
  info.m_startWorldTransform = T;
  s.bodies.push_back(std::make_unique<btRigidBody>(info));
  s.world.addRigidBody(s.bodies.back().get());
  s.shapes.push_back(std::move(shape));
}

// The arm's proxies (shoulder, elbow and hand spheres, upper-arm and forearm capsules) and the
// torso's trunk box and girdle capsule, where the scene puts them.
void addStockBody(StockCloth& s, const SceneModel& m, const ArmRadii& r) {
  const ArmPosture& P = m.W_posture0;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d f = (P.p_h - P.p_e).normalized();
  const auto sphere = [&](double radius, const Eigen::Vector3d& c) {
    if (radius > 0.0)
      addBody(s, std::make_unique<btSphereShape>(static_cast<btScalar>(radius)), c, x);
  };
  const auto capsule = [&](double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    addBody(s,
            std::make_unique<btCapsuleShapeX>(static_cast<btScalar>(radius),
                                              static_cast<btScalar>((b - a).norm())),
            0.5 * (a + b), (b - a).normalized());
  };
  sphere(r.shoulder, P.p_s);
  capsule(r.upper_arm, P.p_s, P.p_e);
  sphere(r.elbow, P.p_e);
  capsule(r.forearm, P.p_e, P.p_h);
  sphere(r.hand, P.p_h + r.hand_offset * f);
  if (m.with_torso) {
    const TorsoProxy& t = m.W_torso;
    auto box = std::make_unique<btBoxShape>(bt(t.trunk_half_extents));
    box->setMargin(0);
    btTransform T;
    T.setOrigin(bt(t.W_T_trunk.translation()));
    const Eigen::Matrix3d R = t.W_T_trunk.linear();
    T.setBasis(btMatrix3x3(static_cast<btScalar>(R(0, 0)), static_cast<btScalar>(R(0, 1)),
                           static_cast<btScalar>(R(0, 2)), static_cast<btScalar>(R(1, 0)),
                           static_cast<btScalar>(R(1, 1)), static_cast<btScalar>(R(1, 2)),
                           static_cast<btScalar>(R(2, 0)), static_cast<btScalar>(R(2, 1)),
                           static_cast<btScalar>(R(2, 2))));
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, box.get());
    info.m_startWorldTransform = T;
    s.bodies.push_back(std::make_unique<btRigidBody>(info));
    s.world.addRigidBody(s.bodies.back().get());
    s.shapes.push_back(std::move(box));
    capsule(t.girdle_radius, t.W_p_girdle_a, t.W_p_girdle_b);
  }
}

// One bending link across each interior edge: the two vertices opposite it.
std::vector<std::pair<int, int>> acrossEdgePairs(const std::vector<std::array<int, 3>>& tris) {
  std::vector<std::array<int, 3>> edge_opp;  // (min, max, opposite vertex)
  for (const auto& t : tris) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[static_cast<std::size_t>(e)];
      const int c = t[static_cast<std::size_t>((e + 1) % 3)];
      edge_opp.push_back(
          {std::min(a, c), std::max(a, c), t[static_cast<std::size_t>((e + 2) % 3)]});
    }
  }
  std::sort(edge_opp.begin(), edge_opp.end());
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i + 1 < edge_opp.size(); ++i) {
    if (edge_opp[i][0] == edge_opp[i + 1][0] && edge_opp[i][1] == edge_opp[i + 1][1] &&
        edge_opp[i][2] != edge_opp[i + 1][2]) {
      pairs.emplace_back(std::min(edge_opp[i][2], edge_opp[i + 1][2]),
                         std::max(edge_opp[i][2], edge_opp[i + 1][2]));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// The scene's sleeve as a stock btSoftBody in s.world, held where the scene's grasp holds it.
void buildStockCloth(StockCloth& s, const DressingSceneConfig& c, const DressingScene& scene,
                     double dt, int iterations) {
  const SceneModel& m = scene.model();
  const GarmentMaterial& mat = c.material;
  const btVector3 g = bt(c.cloth.gravity);
  s.world.setGravity(g);
  btSoftBodyWorldInfo& wi = s.world.getWorldInfo();
  wi.m_gravity = g;
  wi.m_sparsesdf.setDefaultVoxelsz(static_cast<btScalar>(ClothWorldConfig{}.sdf_voxel));
  wi.m_sparsesdf.Reset();
  addStockBody(s, m, c.arm_body.radii);
  const std::vector<Eigen::Vector3d>& W_p = scene.cloth()->nodePositions();
  std::vector<btVector3> x;
  for (const Eigen::Vector3d& p : W_p)
    x.push_back(bt(p));
  std::vector<btScalar> unit(x.size(), 1);
  s.cloth = new btSoftBody(&wi, static_cast<int>(x.size()), x.data(), unit.data());
  btSoftBody& sb = *s.cloth;
  const std::vector<std::pair<int, int>> edges = uniqueEdges(m.garment.triangles);
  for (const auto& t : m.garment.triangles)
    sb.appendFace(t[0], t[1], t[2]);
  sb.m_materials[0]->m_kLST = static_cast<btScalar>(mat.stretch);
  for (const auto& [a, b] : edges)
    sb.appendLink(a, b);
  btSoftBody::Material* bend = sb.appendMaterial();
  bend->m_kLST = static_cast<btScalar>(mat.bend);
  for (const auto& pr : acrossEdgePairs(m.garment.triangles)) {
    if (!std::binary_search(edges.begin(), edges.end(), pr))
      sb.appendLink(pr.first, pr.second, bend);
  }
  sb.m_cfg.piterations = iterations;
  sb.m_cfg.kDP = static_cast<btScalar>(dampingPerStep(mat.damping, dt));
  sb.m_cfg.kDF = static_cast<btScalar>(mat.mu_kinetic);
  sb.m_cfg.kCHR = sb.m_cfg.kKHR = static_cast<btScalar>(c.cloth.contact_hardness);
  sb.m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  sb.setTotalMass(static_cast<btScalar>(mat.mass), true);
  sb.getCollisionShape()->setMargin(static_cast<btScalar>(mat.margin));
  sb.setActivationState(DISABLE_DEACTIVATION);
  s.held = scene.cloth()->graspedNodes();
  for (int i : s.held) {
    sb.setMass(i, 0);
    s.held_start.push_back(sb.m_nodes[i].m_x);
  }
  s.world.addSoftBody(&sb);
}

void BM_StockBulletCloth(benchmark::State& state) {
  DressingSceneConfig c;
  const double dt = 1.0 / static_cast<double>(state.range(0));
  const int iterations = static_cast<int>(state.range(1));
  double links = 0.0, nodes = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    Run r = makeRun(c);  // the scene's placement, mesh and grasp
    auto s = std::make_unique<StockCloth>();
    buildStockCloth(*s, c, *r.scene, dt, iterations);
    const ArmPosture& P = r.scene->model().W_posture0;
    const btVector3 W_dir = bt((P.p_e - P.p_h).normalized());
    const int steps = static_cast<int>(std::lround(1.0 / dt));
    const btScalar sdt = static_cast<btScalar>(dt);
    state.ResumeTiming();
    for (int k = 0; k < steps; ++k) {
      const btScalar d = static_cast<btScalar>(kPullSpeed * (k + 1) * dt);
      for (std::size_t h = 0; h < s->held.size(); ++h) {
        btSoftBody::Node& n = s->cloth->m_nodes[s->held[h]];
        n.m_v = (s->held_start[h] + W_dir * d - n.m_x) / sdt;  // lands on the path this step
      }
      s->world.stepSimulation(sdt, 0, sdt);
    }
    state.PauseTiming();
    for (int i = 0; i < s->cloth->m_nodes.size(); ++i) {
      if (!std::isfinite(s->cloth->m_nodes[i].m_x.length2())) {
        state.SkipWithError("stock cloth: non-finite node");
        break;
      }
    }
    links = static_cast<double>(s->cloth->m_links.size());
    nodes = static_cast<double>(s->cloth->m_nodes.size());
    s.reset();  // tear-down outside the timing
    r = Run{};
    state.ResumeTiming();
  }
  state.counters["nodes"] = nodes;
  state.counters["links"] = links;
}
BENCHMARK(BM_StockBulletCloth)
    ->ArgNames({"rate", "it"})
    ->Args({1600, 5})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3)
    ->Repetitions(3);

struct BareResult {
  Eigen::Vector3d ring = Eigen::Vector3d::Zero();
  Eigen::Vector3d pull = Eigen::Vector3d::Zero();
};

// The bare cloth with a kinematic gripper on the scene's target path, for `seconds` at `dt`:
// the cloth's own sensitivity to its step, with no coupling at all.
BareResult bareCloth(double dt, double seconds) {
  DressingSceneConfig c;
  c.cloth.dt = dt;
  Run r = makeRun(c);
  const SceneModel& m = r.scene->model();
  SleeveParams params = sleeveParams(c.garment);
  params.target_nodes = c.target_nodes;
  const GarmentMesh mesh = makeSleeve(params, garmentPresetName(c.garment));
  ClothWorld world(mesh, c.material, m.W_T_garment, c.cloth, c.arm_body.radii, c.grasp);
  world.setArmPosture(m.W_posture0);
  Eigen::Isometry3d W_T_grip = r.scene->robotD().tcpPoseW();
  world.setGripperPose(W_T_grip);
  world.grasp(c.grasp_radius);
  const Eigen::Vector3d W_dir = (m.W_posture0.p_e - m.W_posture0.p_h).normalized();
  const Eigen::Vector3d start = W_T_grip.translation();
  const int steps = static_cast<int>(std::lround(seconds / dt));
  BareResult out;
  for (int i = 0; i < steps; ++i) {
    W_T_grip.translation() = start + kPullSpeed * (i + 1) * dt * W_dir;
    world.setGripperPose(W_T_grip);
    out.pull = world.step().W_f_pull;
  }
  for (int v : world.armscyeRing())
    out.ring += world.nodePositions()[v];
  out.ring /= static_cast<double>(world.armscyeRing().size());
  return out;
}

// Multi-rate (the cloth at its default step) vs single-rate (cloth 1 ms), 0.5 s of the default
// scene; the same pair for the bare cloth on a kinematic path shows how much is the cloth's own
// dt.
void BM_CouplingError(benchmark::State& state) {
  double d_ring = 0.0, d_pull = 0.0, pull = 0.0, d_tcp = 0.0, d_hand = 0.0;
  double d_ring_bare = 0.0, d_pull_bare = 0.0;
  for (auto _ : state) {
    const BareResult bare_multi = bareCloth(ClothWorldConfig{}.dt, 0.5);
    const BareResult bare_single = bareCloth(1e-3, 0.5);
    d_ring_bare = (bare_multi.ring - bare_single.ring).norm();
    d_pull_bare = (bare_multi.pull - bare_single.pull).norm();
    DressingSceneConfig multi;
    DressingSceneConfig single;
    single.cloth.dt = 1e-3;
    Run a = makeRun(multi);
    Run b = makeRun(single);
    advance(a, 0.5, nullptr);
    advance(b, 0.5, nullptr);
    auto ring = [](const DressingScene& s) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int v : s.cloth()->armscyeRing())
        c += s.cloth()->nodePositions()[v];
      return Eigen::Vector3d(c / static_cast<double>(s.cloth()->armscyeRing().size()));
    };
    d_ring = (ring(*a.scene) - ring(*b.scene)).norm();
    d_pull = (a.scene->lastReport().cloth.W_f_pull - b.scene->lastReport().cloth.W_f_pull).norm();
    pull = b.scene->lastReport().cloth.W_f_pull.norm();
    d_tcp =
        (a.scene->robotD().tcpPoseW().translation() - b.scene->robotD().tcpPoseW().translation())
            .norm();
    d_hand = (a.scene->groundTruth().p_h - b.scene->groundTruth().p_h).norm();
  }
  state.counters["d_ring_mm"] = d_ring * 1e3;
  state.counters["d_pull_N"] = d_pull;
  state.counters["pull_single_N"] = pull;
  state.counters["d_tcp_D_mm"] = d_tcp * 1e3;
  state.counters["d_hand_mm"] = d_hand * 1e3;
  state.counters["d_ring_bare_mm"] = d_ring_bare * 1e3;
  state.counters["d_pull_bare_N"] = d_pull_bare;
}
BENCHMARK(BM_CouplingError)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
