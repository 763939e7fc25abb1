// DressingScene: placement by IK, the stretch opens the elbow only in compliant mode, grasp
// holds or slips with the grip limit, multi-rate coupling against a single-rate run,
// determinism (same process and a fresh one), NaN -> labelled physics_failure.
#include "engine/sim/dressing_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "controllers/cartesian_impedance.hpp"
#include "controllers/optimal_stretch.hpp"

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A coarse, quick cloth (or none).
DressingSceneConfig quickConfig(bool with_cloth) {
  DressingSceneConfig c;
  c.with_cloth = with_cloth;
  c.target_nodes = 400;
  return c;
}

// Both robots hold their initial TCP poses under Cartesian impedance; D's target may move.
struct HoldBoth {
  CartesianImpedanceController I;
  CartesianImpedanceController D;
  HoldBoth(const DressingScene& scene) {
    I.setTarget(toCartesianTarget(scene.stateI()));
    D.setTarget(toCartesianTarget(scene.stateD()));
  }
  SceneCommand operator()(const RobotState& s_I, const RobotState& s_D, double dt) {
    return SceneCommand{I.update(s_I, dt), D.update(s_D, dt)};
  }
};

TEST(DressingScene, InitialTcpsAtHandAndArmscyeGrasp) {
  const DressingScene scene(quickConfig(true));
  const Eigen::Vector3d p_I = scene.robotI().tcpPoseW().translation();
  const Eigen::Vector3d p_D = scene.robotD().tcpPoseW().translation();
  EXPECT_LT((p_I - scene.groundTruth().p_h).norm(), 1e-3);
  EXPECT_LT((p_D - scene.model().W_p_grasp0).norm(), 1e-3);
  ASSERT_NE(scene.cloth(), nullptr);
  EXPECT_GT(scene.cloth()->graspedNodes().size(), 0u);
  EXPECT_NEAR(scene.elbowAngle(), scene.model().config.elbow_angle, 1e-9);
  // D can follow the dressing to its end: the point above the shoulder is inside its reach
  PandaData data(*scene.model().panda);
  Eigen::Isometry3d O_T_end = isometryFromColumnMajor(scene.robotD().readState().O_T_EE);
  const ArmPosture P0 = scene.model().W_posture0;
  O_T_end.translation() =
      scene.model().config.W_T_B_D.inverse() * (P0.p_s + (scene.model().W_p_grasp0 - P0.p_h));
  const PandaIkResult end = solvePandaIk(*scene.model().panda, data, O_T_end, scene.model().q0_D);
  EXPECT_TRUE(end.converged) << end.position_error;
  // The known start in D's frame maps back to the world posture
  const ArmPosture P_D = scene.initialPostureD();
  EXPECT_LT((scene.model().config.W_T_B_D * P_D.p_h - scene.groundTruth().p_h).norm(), 1e-12);
}

// grasp_site: D starts at the top of the seam or of the shirt body's edge (body_width above),
// and holds nodes of that loop only.
TEST(DressingScene, GraspSiteChoosesTheHeldLoop) {
  DressingSceneConfig c = quickConfig(true);
  c.grasp_site = GraspSite::seam;
  const DressingScene seam(c);
  c.grasp_site = GraspSite::body_edge;
  const DressingScene edge(c);
  const Eigen::Vector3d up = seam.model().W_T_garment.linear() * Eigen::Vector3d::UnitZ();
  const double rise = (edge.model().W_p_grasp0 - seam.model().W_p_grasp0).dot(up);
  EXPECT_NEAR(rise, sleeveParams(c.garment).body_width, 0.01);
  const auto in = [](const std::vector<int>& loop, int v) {
    return std::find(loop.begin(), loop.end(), v) != loop.end();
  };
  ASSERT_FALSE(seam.cloth()->graspedNodes().empty());
  for (int v : seam.cloth()->graspedNodes())
    EXPECT_TRUE(in(seam.cloth()->armscyeRing(), v)) << v;
  for (int v : edge.cloth()->graspedNodes())
    EXPECT_TRUE(in(edge.cloth()->heldEdge(), v)) << v;
}

TEST(DressingScene, LoadsAShippedGarmentFile) {
  DressingSceneConfig c;
  c.garment_file = std::string(ARMSCYE_SOURCE_DIR) + "/assets/garments/short_rigid_sleeve.obj";
  c.material = materialPreset(GarmentPreset::short_rigid_sleeve);
  const DressingScene scene(c);
  ASSERT_NE(scene.cloth(), nullptr);
  EXPECT_GT(scene.cloth()->graspedNodes().size(), 0u);
  EXPECT_LT((scene.robotD().tcpPoseW().translation() - scene.model().W_p_grasp0).norm(), 1e-3);
}

// STL has no materials, so nothing tags the armscye: the loop nearest armscye_point (the garment
// origin by default) is taken; a point at the cuff picks the cuff instead.
TEST(DressingScene, UntaggedMeshFindsTheArmscyeNearestItsPoint) {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 400;
  const GarmentMesh sleeve = makeSleeve(params, "short");
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("armscye_untagged_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string stl = (dir / "sleeve.stl").string();
  exportGarmentMesh(sleeve, stl);
  const Eigen::Vector3d ring_c = loopCentroid(sleeve, sleeve.heldEdge());

  DressingSceneConfig c;
  c.garment_file = stl;
  c.material = materialPreset(GarmentPreset::short_rigid_sleeve);
  const DressingScene scene(c);
  const GarmentMesh& m = scene.model().garment;
  EXPECT_LT((loopCentroid(m, m.heldEdge()) - ring_c).norm(), 1e-4);
  EXPECT_NEAR(loopMeanRadius(m, m.heldEdge()), loopMeanRadius(sleeve, sleeve.heldEdge()), 1e-4);
  EXPECT_GT(scene.cloth()->graspedNodes().size(), 0u);

  // The point decides: at the cuff end (x = length) the cuff loop is taken instead.
  MeshLoadOptions at_cuff;
  at_cuff.grasp_point = Eigen::Vector3d(params.length, 0.0, 0.0);
  const GarmentMesh mc = loadGarmentMesh(stl, at_cuff);
  EXPECT_GT((loopCentroid(mc, mc.heldEdge()) - ring_c).norm(), 0.5 * params.length);
  std::filesystem::remove_all(dir);
}

TEST(DressingScene, UnreachablePlacementThrows) {
  DressingSceneConfig c = quickConfig(false);
  c.W_T_B_D = basePlacement({0.25, -2.5, 0.6}, 1.57);
  try {
    const DressingScene scene(c);
    FAIL() << "expected an unreachable placement to throw";
  } catch (const SetupError& e) {  // a set-up that cannot be built, not bad input
    EXPECT_NE(std::string(e.what()).find("robot D"), std::string::npos) << e.what();
  }
}

// What cannot be built is a SetupError where it is thrown; a garment file that is not there is
// bad input.
TEST(DressingScene, SceneFailuresAreTypedWhereThrown) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("armscye_scene_errors_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  DressingSceneConfig c = quickConfig(true);
  c.garment_file = (dir / "absent.obj").string();
  EXPECT_THROW(buildSceneModel(c), InputError);
  c.garment_file = (dir / "bad.obj").string();
  std::ofstream(c.garment_file) << "v 0 0 0\n";
  EXPECT_THROW(buildSceneModel(c), SetupError);
  c = quickConfig(true);
  c.grasp_radius = 1e-3;  // no node of the armscye ring that close to D's fingers
  EXPECT_THROW(DressingScene{c}, SetupError);
  std::filesystem::remove_all(dir);
}

// Robot I under the optimal stretch controller with the ground-truth p_s, p_h (I's frame).
double stretchPsiChange(HumanMode mode, double seconds) {
  DressingSceneConfig c = quickConfig(false);
  c.behaviour.mode = mode;
  DressingScene scene(c);
  OptimalStretchConfig sc;
  sc.max_reach = scene.model().arm.kinematics.l_upper + scene.model().arm.kinematics.l_fore;
  OptimalStretchController stretch(sc);
  HoldBoth hold(scene);
  const double psi0 = scene.elbowAngle();
  const Eigen::Isometry3d W_T_B_I = c.W_T_B_I;
  const int n = static_cast<int>(std::lround(seconds / c.dt));
  for (int i = 0; i < n; ++i) {
    stretch.setPosture(scene.groundTruthIn(W_T_B_I));  // test oracle: the true posture
    const SceneTickReport r =
        scene.tick([&](const RobotState& s_I, const RobotState& s_D, double dt) {
          return SceneCommand{stretch.update(s_I, dt), hold.D.update(s_D, dt)};
        });
    EXPECT_TRUE(r.ok) << scene.failureReason();
    if (!r.ok)
      break;
  }
  return scene.elbowAngle() - psi0;
}

TEST(DressingScene, StretchOpensElbowWhenCompliantNotWhenStatic) {
  const double compliant = stretchPsiChange(HumanMode::compliant, 0.6);
  const double still = stretchPsiChange(HumanMode::static_arm, 0.6);
  std::printf("stretch 0.6 s: dpsi compliant %.2f deg, static %.4f deg\n", compliant / kDeg,
              still / kDeg);
  EXPECT_GT(compliant, 2.0 * kDeg);
  EXPECT_LT(std::abs(still), 1e-9);
}

// A person who leans forward 3 cm while both robots hold still: the true shoulder follows the
// profile, the cloth (and its torso) keep up, and the soft hand, held in place, holds the hand
// back (a rigidly carried arm would move it the full 3 cm): the compliant arm's joints take up
// part of the lean, with a larger force at the hand.
TEST(DressingScene, ALeaningPersonCarriesTheArmAndTheSoftHandHoldsTheHand) {
  struct Run {
    double force_N;
    Eigen::Vector3d p_h;
  };
  const auto run = [](double lean_m) {
    DressingSceneConfig c = quickConfig(true);
    c.behaviour.shoulder_motion.W_ramp = {lean_m, 0.0, 0.0};
    c.behaviour.shoulder_motion.ramp_start_s = 0.05;
    c.behaviour.shoulder_motion.ramp_duration_s = 0.3;
    DressingScene scene(c);
    HoldBoth hold(scene);
    for (int i = 0; i < 500; ++i) {
      EXPECT_TRUE(scene.tick(std::ref(hold)).ok) << scene.failureReason();
      const ShoulderKinematics k = shoulderKinematics(c.behaviour.shoulder_motion, scene.time());
      EXPECT_NEAR((scene.groundTruth().p_s - (c.W_p_shoulder + k.W_d)).norm(), 0.0, 1e-12);
    }
    return Run{scene.lastReport().soft_hand.W_f_on_hand.norm(), scene.groundTruth().p_h};
  };
  const Run still = run(0.0);
  const Run leaning = run(0.03);
  const double hand_m = (leaning.p_h - still.p_h).norm();  // what the lean moved the hand
  std::printf(
      "after 0.5 s: soft-hand force still %.2f N, leaning %.2f N; the lean moved the hand "
      "%.1f mm\n",
      still.force_N, leaning.force_N, 1e3 * hand_m);
  EXPECT_GT(leaning.force_N, still.force_N);
  EXPECT_LT(hand_m, 0.03 - 0.005);  // at least 5 mm held back (16 mm moved, measured)
}

struct GripRun {
  std::size_t slips = 0;
  std::size_t grasped_start = 0;
  std::size_t grasped_end = 0;
};

GripRun holdCloth(double grip_force, double seconds) {
  DressingSceneConfig c = quickConfig(true);
  c.grasp.grip_force = grip_force;
  DressingScene scene(c);
  HoldBoth hold(scene);
  GripRun out;
  out.grasped_start = scene.cloth()->graspedNodes().size();
  const int n = static_cast<int>(std::lround(seconds / c.dt));
  for (int i = 0; i < n; ++i) {
    const SceneTickReport r = scene.tick(std::ref(hold));
    EXPECT_TRUE(r.ok) << scene.failureReason();
    if (!r.ok)
      break;
  }
  out.slips = scene.cloth()->slipEvents().size();
  out.grasped_end = scene.cloth()->graspedNodes().size();
  return out;
}

TEST(DressingScene, ImpedanceGripperHoldsClothWithNormalGripSlipsWithTinyGrip) {
  const GripRun normal = holdCloth(GraspConfig{}.grip_force, 0.4);
  EXPECT_EQ(normal.slips, 0u);
  EXPECT_EQ(normal.grasped_end, normal.grasped_start);
  const GripRun tiny = holdCloth(0.005, 0.4);  // limit 3 mN, far below the sleeve's weight
  EXPECT_GT(tiny.slips, 0u);
  EXPECT_LT(tiny.grasped_end, tiny.grasped_start);
}

// D pulls the ring towards the elbow; returns the final mean pull and ring centroid.
struct PullRun {
  Eigen::Vector3d ring = Eigen::Vector3d::Zero();
  Eigen::Vector3d pull_mean = Eigen::Vector3d::Zero();  // over the last 0.1 s
  Eigen::Vector3d tcp_D = Eigen::Vector3d::Zero();
};

PullRun pullRing(double cloth_dt, double seconds) {
  DressingSceneConfig c = quickConfig(true);
  c.cloth.dt = cloth_dt;
  DressingScene scene(c);
  HoldBoth hold(scene);
  const Eigen::Isometry3d B_T_W = c.W_T_B_D.inverse();
  const ArmPosture& P = scene.model().W_posture0;
  const Eigen::Vector3d dir_D = B_T_W.linear() * (P.p_e - P.p_h).normalized();
  const Eigen::Vector3d start_D = hold.D.target().position;
  const int n = static_cast<int>(std::lround(seconds / c.dt));
  const int tail = static_cast<int>(std::lround(0.1 / c.dt));
  PullRun out;
  for (int i = 0; i < n; ++i) {
    const double t = scene.time();
    hold.D.setTarget(start_D + std::min(0.1 * t, 0.05) * dir_D, hold.D.target().orientation);
    const SceneTickReport r = scene.tick(std::ref(hold));
    EXPECT_TRUE(r.ok) << scene.failureReason();
    if (!r.ok)
      break;
    if (i >= n - tail)
      out.pull_mean += r.cloth.W_f_pull / tail;
  }
  for (int v : scene.cloth()->armscyeRing())
    out.ring += scene.cloth()->nodePositions()[v];
  out.ring /= static_cast<double>(scene.cloth()->armscyeRing().size());
  out.tcp_D = scene.robotD().tcpPoseW().translation();
  return out;
}

TEST(DressingScene, MultiRateCouplingMatchesSingleRate) {
  const PullRun multi = pullRing(ClothWorldConfig{}.dt, 0.4);  // 1 or 2 steps a tick
  const PullRun single = pullRing(1e-3, 0.4);
  const double d_ring = (multi.ring - single.ring).norm();
  const double d_pull = (multi.pull_mean - single.pull_mean).norm();
  const double d_tcp = (multi.tcp_D - single.tcp_D).norm();
  std::printf(
      "coupling (400 nodes, 0.4 s): ring centroid %.2f mm, mean pull %.3f N (single-rate |pull| "
      "%.3f N), D's TCP %.3f mm\n",
      d_ring * 1e3, d_pull, single.pull_mean.norm(), d_tcp * 1e3);
  // The difference includes the cloth's own dt sensitivity, not only the zero-order hold and
  // interpolation of the coupling (1 or 2 cloth steps of 1/1600 s per 1 ms tick): the damping
  // is the same per second at both steps, but the position solver runs 1.6x the corrections per
  // second, a stiffer sleeve of the same material
  // (MaterialResponse.SolverSettingChangesTheSameMaterial). Measured: ring 13 mm apart after the
  // 40 mm pull, the pulls 0.09 N apart (34 mm and 0.03 N with the cloth at 1/400 s and 10
  // iterations, 2.5x fewer corrections per second than 1 kHz).
  EXPECT_LT(d_ring, 0.04);
  EXPECT_LT(d_tcp, 0.002);
  EXPECT_LT(d_pull, 0.5 * single.pull_mean.norm() + 0.1);
}

// The optional cloth-on-arm force reaches the compliant arm.
TEST(DressingScene, ClothOnArmForceIsAppliedWhenEnabled) {
  Eigen::Vector3d p_e[2];
  for (int k = 0; k < 2; ++k) {
    DressingSceneConfig c = quickConfig(true);
    c.apply_cloth_on_arm = (k == 1);
    c.ring_offset = -0.15;  // ring around the forearm: the sagging tube lands on the arm
    DressingScene scene(c);
    HoldBoth hold(scene);
    int contacts = 0;
    for (int i = 0; i < 300; ++i) {
      const SceneTickReport r = scene.tick(std::ref(hold));
      ASSERT_TRUE(r.ok) << scene.failureReason();
      contacts = std::max(contacts, r.cloth.contact_nodes);
    }
    std::printf("cloth on arm %d: max contact nodes %d, last f_arm %.3f N\n", k, contacts,
                scene.lastReport().cloth.W_f_arm.norm());
    p_e[k] = scene.groundTruth().p_e;
  }
  EXPECT_GT((p_e[0] - p_e[1]).norm(), 1e-6);
}

std::uint64_t shortRunHash() {
  DressingScene scene(quickConfig(true));
  HoldBoth hold(scene);
  for (int i = 0; i < 150; ++i)
    scene.tick(std::ref(hold));
  return scene.stateHash();
}

TEST(DressingScene, SameRunSameHashInProcess) {
  const std::uint64_t a = shortRunHash();
  const std::uint64_t b = shortRunHash();
  EXPECT_EQ(a, b);
  // Something moved: the hash depends on the state
  DressingScene fresh(quickConfig(true));
  EXPECT_NE(a, fresh.stateHash());
}

TEST(DressingScene, OneModelGivesManyIdenticalScenes) {
  const std::shared_ptr<const SceneModel> model = buildSceneModel(quickConfig(true));
  const std::uint64_t from_config = shortRunHash();
  for (int k = 0; k < 2; ++k) {
    DressingScene scene(model);
    EXPECT_EQ(&scene.model(), model.get());
    HoldBoth hold(scene);
    for (int i = 0; i < 150; ++i)
      scene.tick(std::ref(hold));
    EXPECT_EQ(scene.stateHash(), from_config) << "scene " << k << " of one model";
  }
  // the geometry alone, without building a scene: D's known start posture and grasp point
  DressingSceneConfig c = quickConfig(false);
  const std::shared_ptr<const SceneModel> geometry = buildSceneModel(c);
  const DressingScene scene(geometry);
  const ArmPosture P = initialPostureIn(*geometry, c.W_T_B_D);
  EXPECT_LT((P.p_e - scene.initialPostureD().p_e).norm(), 1e-12);
  EXPECT_TRUE(geometry->garment.vertices.empty());
  EXPECT_GT((geometry->W_p_grasp0 - geometry->W_posture0.p_h).norm(), 0.05);
}

// Child half of the fresh-process check: prints the hash when asked to.
TEST(DressingScene, HashChild) {
  if (std::getenv("ARMSCYE_SCENE_HASH_CHILD") == nullptr) {
    GTEST_SKIP() << "only run as the child of SameRunSameHashInFreshProcess";
  }
  std::printf("SCENE_HASH=%llu\n", static_cast<unsigned long long>(shortRunHash()));
}

TEST(DressingScene, SameRunSameHashInFreshProcess) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string cmd =
      "ARMSCYE_SCENE_HASH_CHILD=1 '" + self + "' --gtest_filter=DressingScene.HashChild";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::array<char, 512> line{};
  unsigned long long child = 0;
  bool found = false;
  while (std::fgets(line.data(), static_cast<int>(line.size()), pipe) != nullptr) {
    if (std::sscanf(line.data(), "SCENE_HASH=%llu", &child) == 1)
      found = true;
  }
  ASSERT_EQ(pclose(pipe), 0);
  ASSERT_TRUE(found);
  EXPECT_EQ(child, shortRunHash());
}

TEST(DressingScene, NanTorqueIsLabelledPhysicsFailure) {
  DressingScene scene(quickConfig(true));
  HoldBoth hold(scene);
  for (int i = 0; i < 10; ++i)
    scene.tick(std::ref(hold));
  SceneCommand bad = hold(scene.stateI(), scene.stateD(), 1e-3);
  bad.tau_I.tau_J[3] = std::numeric_limits<double>::quiet_NaN();
  const SceneTickReport r = scene.step(bad);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(scene.failed());
  EXPECT_NE(scene.failureReason().find("robot_I"), std::string::npos) << scene.failureReason();
  // Frozen: later ticks do nothing, nothing throws, the state stays finite
  const long long ticks = scene.ticks();
  const std::uint64_t h = scene.stateHash();
  for (int i = 0; i < 5; ++i)
    EXPECT_NO_THROW(scene.tick(std::ref(hold)));
  EXPECT_EQ(scene.ticks(), ticks);
  EXPECT_EQ(scene.stateHash(), h);
  EXPECT_TRUE(scene.robotI().q().allFinite());
}

TEST(DressingScene, HandTornOutOfSoftHandIsAFailure) {
  DressingSceneConfig c = quickConfig(false);
  c.behaviour.mode = HumanMode::static_arm;  // the hand stays put
  c.soft_hand.release_stretch = 0.005;
  DressingScene scene(c);
  HoldBoth hold(scene);
  // Drive I's target 10 cm away from the hand: ~15 N against the 800 N/m grip, ~1.6 cm
  CartesianTarget away = hold.I.target();
  away.position.z() += 0.1;
  hold.I.setTarget(away);
  for (int i = 0; i < 1000 && !scene.failed(); ++i)
    scene.tick(std::ref(hold));
  EXPECT_TRUE(scene.failed());
  EXPECT_NE(scene.failureReason().find("soft_hand"), std::string::npos) << scene.failureReason();
}

}  // namespace
}  // namespace armscye

namespace armscye {
namespace {

TEST(TorsoFromShoulder, TrunkHangsMedialOfTheShoulderJoint) {
  ArmPosture p;
  p.p_s = Eigen::Vector3d(0.0, 0.0, 1.0);
  p.p_e = p.p_s + Eigen::Vector3d(0.22, -0.13, 0.0);
  p.p_h = p.p_e + Eigen::Vector3d(0.17, 0.2, 0.0);
  const TorsoConfig c;
  const double l_upper = 0.253;
  const TorsoProxy t = torsoFromShoulder(c, p, l_upper);
  const double H = l_upper / 0.186;
  // Medial is +y for a person facing +x; the trunk's lateral face lies between the shoulder
  // joint and the midline, closer than the shoulder sphere's radius (a continuous body).
  const Eigen::Vector3d centre = t.W_T_trunk.translation();
  EXPECT_NEAR(centre.y(), 0.5 * 0.259 * H, 1e-12);
  const double lateral_face = centre.y() - t.trunk_half_extents.y();
  EXPECT_GT(lateral_face, p.p_s.y());
  EXPECT_LT(lateral_face - p.p_s.y(), ArmRadii{}.shoulder);
  EXPECT_NEAR(centre.z() + t.trunk_half_extents.z(), p.p_s.z(), 1e-12);  // top at the shoulders
  EXPECT_NEAR(2.0 * t.trunk_half_extents.x(), 0.14 * H, 1e-12);
  EXPECT_EQ(t.W_p_girdle_a, p.p_s);
  EXPECT_GT(t.W_p_girdle_b.y(), p.p_s.y());
  // A given stature wins; a vertical facing direction is refused.
  TorsoConfig tall = c;
  tall.stature_m = 1.8;
  EXPECT_NEAR(2.0 * torsoFromShoulder(tall, p, l_upper).trunk_half_extents.y(), 0.19 * 1.8, 1e-12);
  TorsoConfig up = c;
  up.W_forward = Eigen::Vector3d::UnitZ();
  EXPECT_THROW(torsoFromShoulder(up, p, l_upper), std::invalid_argument);
}

TEST(DressingScene, TorsoIsInTheClothWorldUnlessDisabled) {
  DressingSceneConfig c;
  c.target_nodes = 400;
  DressingScene with(c);
  EXPECT_TRUE(with.model().with_torso);
  EXPECT_DOUBLE_EQ(with.cloth()->maxTorsoPenetration(), 0.0);  // the sleeve starts clear of it
  c.torso.enabled = false;
  DressingScene without(c);
  EXPECT_FALSE(without.model().with_torso);
}

}  // namespace
}  // namespace armscye
