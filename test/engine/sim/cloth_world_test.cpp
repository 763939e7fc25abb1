// ClothWorld: drape on a static arm, grasp hold and slip, contact-force estimate, determinism,
// failure flagging.
#include "engine/sim/cloth_world.hpp"

#include "engine/sim/rest_geodesics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace armscye {
namespace {

// Horizontal straight arm along +x, shoulder at the origin (mannequin of Table III).
ArmPosture horizontalArm() {
  ArmPosture p;
  p.p_s = Eigen::Vector3d(0.0, 0.0, 0.0);
  p.p_e = Eigen::Vector3d(0.253, 0.0, 0.0);
  p.p_h = Eigen::Vector3d(0.517, 0.0, 0.0);
  return p;
}

// Sleeve coaxial with the arm, armscye near the shoulder, touching nothing at the start.
Eigen::Isometry3d coaxialPlacement() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.03, 0.0, 0.0);
  return T;
}

// Sleeve hanging cuff-down: garment +x -> world -z, armscye ring in the plane z = 0.
Eigen::Isometry3d hangingPlacement() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return T;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& x) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) {
    c += p;
  }
  return c / static_cast<double>(x.size());
}

// Both contact paths: the closed-form one (default) and Bullet's sparse SDF.
class ClothWorldDrape : public ::testing::TestWithParam<ArmContact> {};

TEST_P(ClothWorldDrape, SleeveDrapesOnHorizontalArmAndStays) {
  const GarmentPreset preset = GarmentPreset::long_rigid_sleeve;
  SleeveParams params = sleeveParams(preset);
  params.target_nodes = 1000;  // the low end of the preset's range: quick under sanitizers
  const GarmentMesh mesh = makeSleeve(params, "long_rigid_sleeve");
  ClothWorldConfig cfg;
  cfg.arm_contact = GetParam();
  ClothWorld world(mesh, materialPreset(preset), coaxialPlacement(), cfg);
  world.setArmPosture(horizontalArm());
  EXPECT_DOUBLE_EQ(world.maxArmPenetration(), 0.0);

  const int steps = static_cast<int>(std::lround(2.0 / world.config().dt));  // 2 s
  double worst = 0.0;
  Eigen::Vector3d f_arm_mean = Eigen::Vector3d::Zero();
  int f_samples = 0;
  for (int i = 0; i < steps; ++i) {
    const ClothStepReport r = world.step();
    ASSERT_TRUE(r.ok) << world.failureReason();
    worst = std::max(worst, world.maxArmPenetration());
    if (i >= steps - steps / 4) {  // the last 0.5 s: resting
      f_arm_mean += r.W_f_arm;
      ++f_samples;
    }
  }
  EXPECT_LE(worst, 0.005) << "a node went deeper than 5 mm into the arm";
  std::printf("drape: %zu nodes, worst penetration %.2f mm\n", world.nodePositions().size(),
              worst * 1e3);

  // Still on the arm: the tube hangs round it, its centroid just below the axis.
  const Eigen::Vector3d c = centroid(world.nodePositions());
  EXPECT_GT(c.z(), -0.08);
  EXPECT_LT(c.z(), 0.0);  // it did fall onto the arm
  EXPECT_GT(c.x(), 0.15);
  EXPECT_LT(c.x(), 0.45);
  EXPECT_LT(std::abs(c.y()), 0.02);

  // Resting cloth: the arm carries its weight (the momentum-balance estimate, averaged).
  f_arm_mean /= f_samples;
  const double weight = world.totalMass() * 9.81;
  std::printf("drape: weight %.3f N, mean cloth-on-arm force (%.3f, %.3f, %.3f) N\n", weight,
              f_arm_mean.x(), f_arm_mean.y(), f_arm_mean.z());
  EXPECT_NEAR(f_arm_mean.z(), -weight, 0.15 * weight);
  EXPECT_NEAR(f_arm_mean.x(), 0.0, 0.15 * weight);
  EXPECT_NEAR(f_arm_mean.y(), 0.0, 0.15 * weight);
}

INSTANTIATE_TEST_SUITE_P(Contact, ClothWorldDrape,
                         ::testing::Values(ArmContact::exact, ArmContact::sparse_sdf),
                         [](const ::testing::TestParamInfo<ArmContact>& info) {
                           return info.param == ArmContact::exact ? std::string("Exact")
                                                                  : std::string("SparseSdf");
                         });

// The two contact paths describe the same arm: 1 s of draping on a still arm, then 1 s with the arm
// lifted 5 cm and swung 10 deg about the shoulder (the proxies' velocities enter both paths'
// contacts and friction). The node clouds agree to about the SDF's interpolation error plus the
// solver's response to it (~1-2 mm measured); the cloth rides up with the arm in both.
TEST(ClothWorld, ExactContactsAgreeWithSparseSdf) {
  const GarmentPreset preset = GarmentPreset::long_rigid_sleeve;
  SleeveParams params = sleeveParams(preset);
  params.target_nodes = 1000;
  const GarmentMesh mesh = makeSleeve(params, "long_rigid_sleeve");
  struct Drape {
    std::vector<Eigen::Vector3d> x;
    double contacts = 0.0;  // contact nodes per step over the last 0.1 s
    double worst = 0.0;     // deepest node while the arm moves [m]
  };
  const auto drape = [&](ArmContact contact) {
    ClothWorldConfig cfg;
    cfg.arm_contact = contact;
    ClothWorld world(mesh, materialPreset(preset), coaxialPlacement(), cfg);
    const ArmPosture rest = horizontalArm();
    world.setArmPosture(rest);
    const int steps = static_cast<int>(std::lround(1.0 / world.config().dt));
    Drape out;
    for (int i = 0; i < 2 * steps; ++i) {
      if (i >= steps) {  // lift and swing over 1 s
        const double u = static_cast<double>(i + 1 - steps) / steps;
        const Eigen::AngleAxisd swing(u * 10.0 * std::numbers::pi / 180.0,
                                      Eigen::Vector3d::UnitZ());
        ArmPosture p;
        p.p_s = rest.p_s + Eigen::Vector3d(0.0, 0.0, 0.05 * u);
        p.p_e = p.p_s + swing * (rest.p_e - rest.p_s);
        p.p_h = p.p_s + swing * (rest.p_h - rest.p_s);
        world.setArmPosture(p);
      }
      const int contacts = world.step().contact_nodes;
      if (i >= 2 * steps - steps / 10)
        out.contacts += contacts / static_cast<double>(steps / 10);
      if (i >= steps) {
        out.worst = std::max(out.worst, world.maxArmPenetration());
      }
    }
    out.x = world.nodePositions();
    return out;
  };
  const Drape exact = drape(ArmContact::exact);
  const Drape sdf = drape(ArmContact::sparse_sdf);
  ASSERT_EQ(exact.x.size(), sdf.x.size());
  double mean = 0.0;
  for (std::size_t i = 0; i < exact.x.size(); ++i) {
    mean += (exact.x[i] - sdf.x[i]).norm() / static_cast<double>(exact.x.size());
  }
  const double centroid_gap = (centroid(exact.x) - centroid(sdf.x)).norm();
  std::printf(
      "exact vs sdf: mean node distance %.2f mm, centroid gap %.2f mm, contact nodes %.1f vs %.1f, "
      "worst penetration while moving %.2f vs %.2f mm, centroid z %.3f vs %.3f m\n",
      mean * 1e3, centroid_gap * 1e3, exact.contacts, sdf.contacts, exact.worst * 1e3,
      sdf.worst * 1e3, centroid(exact.x).z(), centroid(sdf.x).z());
  EXPECT_LT(centroid_gap, 0.003);
  EXPECT_LT(mean, 0.005);
  EXPECT_GT(exact.contacts, 0.0);
  EXPECT_NEAR(exact.contacts, sdf.contacts, 0.25 * sdf.contacts);  // 100 against 82 at 1/1600 s
  EXPECT_LE(exact.worst, 0.005);
  // Carried up: at rest the centroid is below the axis (the drape test); the arm rose 5 cm.
  EXPECT_GT(centroid(exact.x).z(), 0.0);
}

struct HangResult {
  std::vector<SlipEvent> slips;
  int grasped_start = 0;
  int grasped_end = 0;
  double mean_pull_end = 0.0;  // mean |W_f_pull| over the last 0.2 s [N]
  double weight = 0.0;
  double centroid_z = 0.0;
};

HangResult hang(double grip_force, double mu, double seconds, double tether_strain = 0.0) {
  const GarmentPreset preset = GarmentPreset::short_rigid_sleeve;
  SleeveParams params = sleeveParams(preset);
  params.target_nodes = 400;  // coarse: keeps the test quick under sanitizers
  const GarmentMesh mesh = makeSleeve(params, "short_rigid_sleeve");
  GraspConfig g;
  g.grip_force = grip_force;
  g.mu = mu;
  GarmentMaterial material = materialPreset(preset);
  material.tether_strain = tether_strain;
  ClothWorld world(mesh, material, hangingPlacement(), ClothWorldConfig{}, ArmRadii{}, g);
  // Gripper at the ring on the +y side, holding the whole ring quarter around it.
  const double r_out = params.r_armscye + params.body_width;
  Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
  W_T_grip.translation() = Eigen::Vector3d(0.0, r_out, 0.0);
  world.setGripperPose(W_T_grip);
  HangResult out;
  out.grasped_start = world.grasp(0.1);
  out.weight = world.totalMass() * 9.81;
  const int steps = static_cast<int>(std::lround(seconds / world.config().dt));
  const int tail = static_cast<int>(std::lround(0.2 / world.config().dt));
  for (int i = 0; i < steps; ++i) {
    const ClothStepReport r = world.step();
    EXPECT_TRUE(r.ok) << world.failureReason();
    if (i >= steps - tail) {
      out.mean_pull_end += r.W_f_pull.norm() / tail;
    }
  }
  out.slips = world.slipEvents();
  std::printf(
      "hang: limit %.2f N, weight %.3f N, grasped %d, mean pull (last 0.2 s) %.3f N, %zu "
      "releases\n",
      2.0 * grip_force * mu, out.weight, out.grasped_start, out.mean_pull_end, out.slips.size());
  out.grasped_end = static_cast<int>(world.graspedNodes().size());
  out.centroid_z = centroid(world.nodePositions()).z();
  return out;
}

TEST(OrderLinksByColour, PathIsSplitIntoDisjointRuns) {
  // 0-1-2-3: colours 0, 1, 0 -> (0,1), (2,3), then (1,2).
  const std::vector<ClothLink> out = orderLinksByColour({{0, 1}, {1, 2, true}, {2, 3}}, 4);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].a, 0);
  EXPECT_EQ(out[1].a, 2);
  EXPECT_EQ(out[2].a, 1);
  EXPECT_TRUE(out[2].bending);  // the flag travels with its link
}

TEST(OrderLinksByColour, SleeveLinksArePermutedAndNeighboursRarelyShareANode) {
  SleeveParams params = sleeveParams(GarmentPreset::long_rigid_sleeve);
  params.target_nodes = 1000;
  const GarmentMesh mesh = makeSleeve(params, "long_rigid_sleeve");
  const std::vector<std::pair<int, int>> edges = uniqueEdges(mesh.triangles);
  std::vector<ClothLink> links;
  links.reserve(edges.size());
  for (const auto& [a, b] : edges) {
    links.push_back({a, b, false});
  }
  const int n = static_cast<int>(mesh.vertices.size());
  const auto shared = [](const std::vector<ClothLink>& v) {
    int count = 0;
    for (std::size_t i = 1; i < v.size(); ++i) {
      const ClothLink& p = v[i - 1];
      const ClothLink& q = v[i];
      count += (p.a == q.a || p.a == q.b || p.b == q.a || p.b == q.b) ? 1 : 0;
    }
    return count;
  };
  const std::vector<ClothLink> out = orderLinksByColour(links, n);
  ASSERT_EQ(out.size(), links.size());
  std::vector<std::pair<int, int>> back;
  back.reserve(out.size());
  for (const ClothLink& l : out) {
    back.emplace_back(l.a, l.b);
  }
  std::sort(back.begin(), back.end());
  EXPECT_EQ(back, edges);
  // Vertex order: most neighbours share a node; colour order: only at colour boundaries.
  std::printf("links %zu: neighbours sharing a node, vertex order %d, colour order %d\n",
              links.size(), shared(links), shared(out));
  EXPECT_GT(shared(links), static_cast<int>(links.size()) / 2);
  EXPECT_LT(shared(out), 32);
  // Deterministic.
  const std::vector<ClothLink> again = orderLinksByColour(links, n);
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out[i].a, again[i].a);
    ASSERT_EQ(out[i].b, again[i].b);
  }
}

TEST(OrderLinksByColour, RejectsLinksOutsideTheNodes) {
  EXPECT_THROW(orderLinksByColour({{0, 4}}, 4), std::invalid_argument);
  EXPECT_THROW(orderLinksByColour({{-1, 2}}, 4), std::invalid_argument);
  EXPECT_THROW(orderLinksByColour({{2, 2}}, 4), std::invalid_argument);
  EXPECT_THROW(orderLinksByColour({}, -1), std::invalid_argument);
  EXPECT_TRUE(orderLinksByColour({}, 0).empty());
}

TEST(ClothWorld, GraspBelowLimitHolds) {
  const HangResult r = hang(5.0, 0.4, 1.0);  // limit 4 N, weight 0.39 N
  ASSERT_GE(r.grasped_start, 3);
  EXPECT_TRUE(r.slips.empty());
  EXPECT_EQ(r.grasped_end, r.grasped_start);
  EXPECT_GT(r.centroid_z, -0.3);  // still hanging from the gripper
  // Hanging nearly still, the pull is the weight.
  EXPECT_NEAR(r.mean_pull_end, r.weight, 0.25 * r.weight);
}

TEST(ClothWorld, GraspBeyondLimitSlips) {
  const HangResult r = hang(0.5, 0.2, 1.0);  // limit 0.2 N < weight 0.39 N
  ASSERT_GE(r.grasped_start, 3);
  ASSERT_FALSE(r.slips.empty());
  EXPECT_EQ(r.grasped_end, 0);
  EXPECT_EQ(r.slips.back().nodes_left, 0);
  // The held patch slid in the fingers with the pads' friction limit, then left them.
  EXPECT_NEAR(r.slips.front().pull, r.slips.front().limit, 0.02 * r.slips.front().limit);
  EXPECT_DOUBLE_EQ(r.slips.front().limit, 0.2);
  EXPECT_GT(r.slips.front().t, 0.0);
  EXPECT_LT(r.centroid_z, -0.5);  // the released sleeve fell
}

// The same slip with tethers: each node let go takes its tethers along (the others keep theirs,
// re-indexed), so the grasp slips node by node and the sleeve falls once the last one goes.
TEST(ClothTethers, ASlippingGraspLetsItsTethersGo) {
  const HangResult r = hang(0.5, 0.2, 1.0, 0.0914);
  ASSERT_GE(r.grasped_start, 3);
  EXPECT_EQ(r.slips.size(), static_cast<std::size_t>(r.grasped_start));  // one node at a time
  EXPECT_EQ(r.grasped_end, 0);
  EXPECT_GT(r.slips.front().pull, 0.9 * r.slips.front().limit);
  EXPECT_LT(r.centroid_z, -0.5);  // nothing holds it any more
  // Below the limit the tethered grasp holds like the plain one.
  const HangResult held = hang(70.0, 0.3, 1.0, 0.0914);
  EXPECT_TRUE(held.slips.empty());
  EXPECT_NEAR(held.mean_pull_end, held.weight, 0.05 * held.weight);
}

// The sleeve's cuff ring: the vertices at the far end of its axis.
std::vector<int> cuffNodes(const GarmentMesh& mesh, const SleeveParams& params) {
  std::vector<int> cuff;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (std::abs(mesh.vertices[i].x() - params.length) < 1e-9) {
      cuff.push_back(static_cast<int>(i));
    }
  }
  return cuff;
}

// The grasp as a pinch: a sleeve hangs from the gripper at the shirt body's edge with a load on
// its cuff (raised over 0.3 s, so it does not overshoot), still or dragged sideways at 0.3 m/s. The
// held nodes stay on their gripper points at every pull below the slip limit, the pull is the
// weight and the load (still), and the cloth's momentum balance closes with the grasp's force (no
// body: nothing else acts).
struct PinchRun {
  double worst_lag = 0.0;     // largest distance of a held node from its gripper point [m]
  double pull = 0.0;          // mean |W_f_pull| over the last 0.1 s [N]
  double weight = 0.0;        // [N]
  double momentum_gap = 0.0;  // mean |W_f_body_momentum| over the run [N]
  int grasped_start = 0;
  int grasped_end = 0;
  std::size_t slips = 0;
  double first_slip_pull = 0.0;  // [N]
};

PinchRun pinch(double load, double speed, double grip_force, double seconds = 0.8) {
  const GarmentPreset preset = GarmentPreset::short_rigid_sleeve;
  SleeveParams params = sleeveParams(preset);
  params.target_nodes = 400;
  const GarmentMesh mesh = makeSleeve(params, "short_rigid_sleeve");
  const std::vector<int> cuff = cuffNodes(mesh, params);
  EXPECT_GT(cuff.size(), 5u);
  GraspConfig g;
  g.grip_force = grip_force;
  ClothWorld world(mesh, materialPreset(preset), hangingPlacement(), ClothWorldConfig{}, ArmRadii{},
                   g);
  Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
  W_T_grip.translation() = Eigen::Vector3d(0.0, params.r_armscye + params.body_width, 0.0);
  world.setGripperPose(W_T_grip);
  PinchRun out;
  out.grasped_start = world.grasp(0.1);
  std::vector<int> held = world.graspedNodes();
  std::vector<Eigen::Vector3d> G_p;  // the held nodes in the gripper frame
  for (int v : held) {
    G_p.push_back(W_T_grip.inverse() * world.nodePositions()[static_cast<std::size_t>(v)]);
  }
  out.weight = world.totalMass() * 9.81;
  const double dt = world.config().dt;
  const double ramp = 0.3;  // [s]
  const int steps = static_cast<int>(std::lround(seconds / dt));
  const int tail = static_cast<int>(std::lround(0.1 / dt));
  for (int i = 0; i < steps && !world.graspedNodes().empty(); ++i) {
    const double f = load * std::min(1.0, i * dt / ramp) / static_cast<double>(cuff.size());
    world.setNodeForces(cuff, std::vector<Eigen::Vector3d>(cuff.size(), Eigen::Vector3d(0, 0, -f)));
    W_T_grip.translation().x() += speed * dt;
    world.setGripperPose(W_T_grip);
    const ClothStepReport r = world.step();
    EXPECT_TRUE(r.ok) << world.failureReason();
    out.momentum_gap += r.W_f_body_momentum.norm() / steps;
    if (i >= steps - tail) {
      out.pull += r.W_f_pull.norm() / tail;
    }
    for (std::size_t j = 0; j < held.size(); ++j) {
      const auto& still = world.graspedNodes();
      if (std::find(still.begin(), still.end(), held[j]) == still.end()) {
        continue;  // slipped: no longer held
      }
      const Eigen::Vector3d& x = world.nodePositions()[static_cast<std::size_t>(held[j])];
      out.worst_lag = std::max(out.worst_lag, (x - W_T_grip * G_p[j]).norm());
    }
  }
  out.grasped_end = static_cast<int>(world.graspedNodes().size());
  out.slips = world.slipEvents().size();
  out.first_slip_pull = out.slips > 0 ? world.slipEvents().front().pull : 0.0;
  std::printf(
      "pinch: load %.0f N, speed %.1f m/s, limit %.0f N: %d -> %d held, worst lag %.3f mm, pull "
      "%.2f N (weight + load %.2f N), momentum gap %.3g N\n",
      load, speed, 2.0 * grip_force * g.mu, out.grasped_start, out.grasped_end, 1e3 * out.worst_lag,
      out.pull, out.weight + load, out.momentum_gap);
  return out;
}

TEST(ClothGrasp, HeldNodesStayOnTheGripperAtEveryPullBelowTheLimit) {
  for (const double load : {2.0, 10.0, 20.0}) {
    for (const double speed : {0.0, 0.3}) {
      const PinchRun r = pinch(load, speed, 70.0);  // limit 42 N
      ASSERT_GE(r.grasped_start, 3);
      EXPECT_EQ(r.slips, 0u) << load << " N";
      EXPECT_EQ(r.grasped_end, r.grasped_start);
      EXPECT_LE(r.worst_lag, 0.003) << load << " N at " << speed << " m/s";
      // Momentum: the grasp's force closes the balance (float round-off of the positions).
      EXPECT_LT(r.momentum_gap, 0.01 * (r.weight + load)) << load << " N";
      if (speed == 0.0) {  // hanging still, the gripper carries the weight and the load
        EXPECT_NEAR(r.pull, r.weight + load, 0.05 * (r.weight + load)) << load << " N";
      }
    }
  }
}

TEST(ClothGrasp, SlipsAtTheFingersCoulombLimitAndNotBelow) {
  const double grip = 20.0;  // limit 2 x 0.3 x 20 = 12 N
  const double limit = 2.0 * 0.3 * grip;
  const PinchRun below = pinch(0.9 * limit, 0.0, grip);
  EXPECT_EQ(below.slips, 0u);
  EXPECT_EQ(below.grasped_end, below.grasped_start);
  EXPECT_NEAR(below.pull, below.weight + 0.9 * limit, 0.05 * limit);
  const PinchRun above = pinch(1.15 * limit, 0.0, grip);
  EXPECT_GT(above.slips, 0u);
  EXPECT_LT(above.grasped_end, above.grasped_start);
  // The patch slid out with the pads' friction: the pull at the first release is the limit.
  EXPECT_NEAR(above.first_slip_pull, limit, 0.02 * limit);
}

TEST(ClothWorld, DeterministicNodePositions) {
  const auto run = [] {
    SleeveParams params = sleeveParams(GarmentPreset::long_rigid_sleeve);
    params.target_nodes = 600;
    const GarmentMesh mesh = makeSleeve(params);
    ClothWorld world(mesh, materialPreset(GarmentPreset::long_rigid_sleeve), coaxialPlacement());
    ArmPosture arm = horizontalArm();
    Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
    W_T_grip.translation() = Eigen::Vector3d(0.03, 0.0, 0.12);
    world.setGripperPose(W_T_grip);
    world.grasp(0.05);
    for (int i = 0; i < 150; ++i) {
      arm.p_h.z() += 1e-4;  // moving arm: kinematic velocities enter the contacts
      world.setArmPosture(arm);
      W_T_grip.translation().x() += 2e-4;
      world.setGripperPose(W_T_grip);
      world.step();
    }
    return world.nodePositions();
  };
  const auto a = run();
  const auto b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i], b[i]) << "node " << i;
  }
}

TEST(ClothWorld, NonFiniteInputFlagsFailureWithoutThrowing) {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 200;
  ClothWorld world(makeSleeve(params), GarmentMaterial{}, coaxialPlacement());
  ArmPosture arm = horizontalArm();
  arm.p_e.x() = std::numeric_limits<double>::quiet_NaN();
  world.setArmPosture(arm);
  EXPECT_TRUE(world.failed());
  EXPECT_FALSE(world.step().ok);
  EXPECT_NE(world.failureReason().find("non-finite"), std::string::npos);
}

TEST(ClothWorld, ExplosionIsFlagged) {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 200;
  ClothWorldConfig cfg;
  cfg.max_node_speed = 0.05;  // a free fall passes this within ~5 ms
  ClothWorld world(makeSleeve(params), GarmentMaterial{}, coaxialPlacement(), cfg);
  bool ok = true;
  for (int i = 0; i < 40 && ok; ++i) {
    ok = world.step().ok;
  }
  EXPECT_FALSE(ok);
  EXPECT_TRUE(world.failed());
  EXPECT_NE(world.failureReason().find("explosion"), std::string::npos);
}

// A garment placed through the arm starts outside it at rest: pushed out by the first step
// instead, its nodes would leave with depth / dt, an explosion at 1/1600 s.
TEST(ClothWorld, PlacementOverlapIsResolvedAtRest) {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 300;
  const GarmentMesh mesh = makeSleeve(params);
  Eigen::Isometry3d through = coaxialPlacement();
  through.translation().y() = params.r_armscye;  // the sleeve's wall runs along the arm's axis
  ClothWorldConfig cfg;
  cfg.dt = 1.0 / 1600.0;
  bool pushed_ok = true;
  {
    ClothWorld pushed(mesh, GarmentMaterial{}, through, cfg);
    pushed.setArmPosture(horizontalArm());
    ASSERT_GT(pushed.maxArmPenetration(), 0.03);
    for (int i = 0; i < 80 && pushed_ok; ++i)
      pushed_ok = pushed.step().ok;
  }
  ClothWorld world(mesh, GarmentMaterial{}, through, cfg);
  world.setArmPosture(horizontalArm());
  const std::vector<Eigen::Vector3d> before = world.nodePositions();
  const int moved = world.resolvePenetrations();
  EXPECT_EQ(world.maxArmPenetration(), 0.0);
  int displaced = 0;
  for (std::size_t i = 0; i < before.size(); ++i)
    displaced += (world.nodePositions()[i] - before[i]).norm() > 0.0 ? 1 : 0;
  EXPECT_EQ(displaced, moved);
  EXPECT_GT(moved, 10);
  bool ok = true;
  for (int i = 0; i < 80 && ok; ++i)  // 50 ms
    ok = world.step().ok;
  std::printf("overlap placement: %d of %zu nodes moved out; pushed by the step: %s\n", moved,
              before.size(), pushed_ok ? "ran" : "exploded");
  EXPECT_TRUE(ok) << world.failureReason();
  EXPECT_FALSE(pushed_ok);  // what the resolution prevents
  // Nothing to resolve: nothing moves.
  ClothWorld clear(mesh, GarmentMaterial{}, coaxialPlacement(), cfg);
  clear.setArmPosture(horizontalArm());
  const std::vector<Eigen::Vector3d> clear_before = clear.nodePositions();
  EXPECT_EQ(clear.resolvePenetrations(), 0);
  EXPECT_EQ(clear.nodePositions(), clear_before);
}

TEST(ClothWorld, RejectsBadConfig) {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 200;
  const GarmentMesh mesh = makeSleeve(params);
  ClothWorldConfig cfg;
  cfg.dt = 0.0;
  EXPECT_THROW(ClothWorld(mesh, GarmentMaterial{}, Eigen::Isometry3d::Identity(), cfg),
               std::invalid_argument);
  GarmentMaterial bad;
  bad.stretch = 1.5;
  EXPECT_THROW(ClothWorld(mesh, bad, Eigen::Isometry3d::Identity()), std::runtime_error);
}

}  // namespace
}  // namespace armscye

namespace armscye {
namespace {

// --- Coulomb friction, tested the way a tribologist would --------------------------------------

// A flat square patch of cloth (side 0.1 m, 11 x 11 nodes) in the garment xy plane, its
// boundary as the "armscye" so the gripper can hold its front edge (+x).
GarmentMesh clothPatch() {
  constexpr int n = 10;
  constexpr double h = 0.01;
  std::vector<Eigen::Vector3d> v;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      v.emplace_back((i - n / 2) * h, (j - n / 2) * h, 0.0);
    }
  }
  std::vector<std::array<int, 3>> t;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      const int b = a + 1;
      const int c = a + n + 1;
      const int d = c + 1;
      if ((i + j) % 2 == 0) {  // alternate the diagonals: no sideways bias
        t.push_back({a, b, d});
        t.push_back({a, d, c});
      } else {
        t.push_back({a, b, c});
        t.push_back({b, d, c});
      }
    }
  }
  GarmentMesh mesh;
  mesh.name = "patch";
  mesh.vertices = v;
  mesh.triangles = t;
  mesh.armscye_tagged.assign(t.size(), 0);
  mesh.boundary_loops = boundaryLoops(static_cast<int>(v.size()), t, "patch");
  mesh.held_loop = 0;
  mesh.seam = mesh.boundary_loops[0];
  return mesh;
}

// A cotton-like patch: 150 g/m^2, the default's Coulomb coefficients, no velocity damping (kDP
// removes a fraction of the velocity per step: 0.02 at 400 Hz is a drag of 8 / s, which would
// hide the friction in these tests).
GarmentMaterial patchMaterial() {
  GarmentMaterial m;
  m.mass = 0.15 * 0.1 * 0.1;
  m.damping = 0.0;
  return m;
}

// A thick straight "arm" (radius 0.3 m: nearly flat under a 0.1 m patch) rising at `theta`
// along x, and the patch laid on its top, 1 mm above the contact margin, 0.6 m up the axis.
struct Incline {
  ArmPosture arm;
  ArmRadii radii;
  Eigen::Vector3d W_axis;  // uphill
  Eigen::Isometry3d W_T_patch;
};

Incline incline(double theta) {
  Incline s;
  s.W_axis = Eigen::Vector3d(std::cos(theta), 0.0, std::sin(theta));
  const Eigen::Vector3d W_n(-std::sin(theta), 0.0, std::cos(theta));
  s.arm.p_s = Eigen::Vector3d::Zero();
  s.arm.p_e = 1.0 * s.W_axis;
  s.arm.p_h = 2.0 * s.W_axis;
  s.radii = ArmRadii{0.3, 0.3, 0.0, 0.3, 0.3, 0.0};
  s.W_T_patch = Eigen::Isometry3d::Identity();
  s.W_T_patch.linear().col(0) = s.W_axis;
  s.W_T_patch.linear().col(1) = Eigen::Vector3d::UnitY();
  s.W_T_patch.linear().col(2) = W_n;
  s.W_T_patch.translation() = 0.6 * s.W_axis + (0.3 + patchMaterial().margin + 0.001) * W_n;
  return s;
}

// How far the patch's centroid moved down the slope in `seconds` [m].
double slideDown(double theta_deg, double seconds) {
  const Incline s = incline(theta_deg * std::numbers::pi / 180.0);
  ClothWorld world(clothPatch(), patchMaterial(), s.W_T_patch, ClothWorldConfig{}, s.radii);
  world.setArmPosture(s.arm);
  const Eigen::Vector3d c0 = centroid(world.nodePositions());
  const int steps = static_cast<int>(std::lround(seconds / world.config().dt));
  for (int i = 0; i < steps; ++i) {
    EXPECT_TRUE(world.step().ok) << world.failureReason();
  }
  return -(centroid(world.nodePositions()) - c0).dot(s.W_axis);
}

// A test rig's clamp and load: pinned nodes stay where they are, and a force on the free patch
// (no gravity) accelerates it as F / m; the momentum readout leaves the rig's load out.
TEST(ClothWorld, PinnedNodesStayAndNodeForcesAccelerate) {
  ClothWorldConfig cfg;
  cfg.gravity = Eigen::Vector3d::Zero();
  GarmentMaterial m = patchMaterial();
  {
    ClothWorld world(clothPatch(), m, Eigen::Isometry3d::Identity(), cfg);
    world.pinNodes({0, 1});
    const Eigen::Vector3d p0 = world.nodePositions()[0];
    const int n = static_cast<int>(world.nodePositions().size());
    world.setNodeForces({n - 1}, {Eigen::Vector3d(0.0, 0.0, 0.05)});
    for (int i = 0; i < 200; ++i) {
      ASSERT_TRUE(world.step().ok) << world.failureReason();
    }
    EXPECT_EQ(world.nodePositions()[0], p0);
    EXPECT_GT(world.nodePositions()[static_cast<std::size_t>(n - 1)].z(), 0.01);
    EXPECT_THROW(world.pinNodes({n}), std::invalid_argument);
    EXPECT_THROW(world.setNodeForces({0}, {}), std::invalid_argument);
    EXPECT_THROW(world.setNodeForces({0}, {Eigen::Vector3d(NAN, 0, 0)}), std::invalid_argument);
  }
  m.damping = 0.0;
  ClothWorld world(clothPatch(), m, Eigen::Isometry3d::Identity(), cfg);
  const int n = static_cast<int>(world.nodePositions().size());
  std::vector<int> all(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> W_f(static_cast<std::size_t>(n), Eigen::Vector3d(0.0, 0.0, 0.001));
  for (int i = 0; i < n; ++i) {
    all[static_cast<std::size_t>(i)] = i;
  }
  world.setNodeForces(all, W_f);
  const double seconds = 0.5;
  double worst = 0.0;  // nothing but the rig pushes the cloth: the balance reads ~0
  for (int i = 0, steps = static_cast<int>(std::lround(seconds / cfg.dt)); i < steps; ++i) {
    const ClothStepReport r = world.step();
    ASSERT_TRUE(r.ok);
    worst = std::max(worst, r.W_f_body_momentum.norm());
  }
  // What is left is single-precision round-off: Bullet's velocities are (x - x_prev) / dt of
  // float positions, so an ulp of |x| (the patch flies 8.6 m) is a force of m ulp / dt^2 per
  // node. The load it must leave out is 0.1 N.
  double x_max = 0.0;
  for (const Eigen::Vector3d& x : world.nodePositions())
    x_max = std::max(x_max, x.norm());
  const double round_off =
      world.totalMass() * std::numeric_limits<float>::epsilon() * x_max / (cfg.dt * cfg.dt);
  std::printf(
      "momentum readout without the load: %.2f mN (float round-off %.2f mN, load %.0f mN)\n",
      worst * 1e3, round_off * 1e3, n * 1.0);
  EXPECT_LT(worst, round_off);
  const double a = n * 0.001 / world.totalMass();
  EXPECT_NEAR(centroid(world.nodePositions()).z(), 0.5 * a * seconds * seconds, 0.01 * a);
}

TEST(ClothFriction, PatchOnAnInclineHoldsBelowTheFrictionAngleAndSlidesAbove) {
  const GarmentMaterial m = patchMaterial();
  const double angle_deg = std::atan(m.mu_static) * 180.0 / std::numbers::pi;  // 17.2 deg
  const double below = slideDown(angle_deg - 5.0, 1.0);
  const double above = slideDown(angle_deg + 5.0, 0.5);
  // Sliding: a = g (sin theta - mu_k cos theta) from the moment it lands (~15 ms fall).
  const double th = (angle_deg + 5.0) * std::numbers::pi / 180.0;
  const double a = 9.81 * (std::sin(th) - m.mu_kinetic * std::cos(th));
  const double expected = 0.5 * a * 0.485 * 0.485;
  std::printf(
      "incline: friction angle %.1f deg; -5 deg slid %.2f mm in 1 s; +5 deg slid %.1f mm "
      "in 0.5 s (Coulomb %.1f mm)\n",
      angle_deg, below * 1e3, above * 1e3, expected * 1e3);
  EXPECT_LT(std::abs(below), 0.001);
  EXPECT_NEAR(above, expected, 0.15 * expected);
}

// Node depths inside the body: a patch laid 10 cm inside the thick capsule reads 10 cm, the same
// patch above it 0; the torso counts too.
TEST(ClothWorld, NodePenetrationsReadTheBodysTrueShapes) {
  const Incline s = incline(0.0);
  Eigen::Isometry3d W_T_inside = s.W_T_patch;
  W_T_inside.translation().z() = 0.2;  // axis at z 0, radius 0.3
  ClothWorld world(clothPatch(), patchMaterial(), W_T_inside, ClothWorldConfig{}, s.radii);
  world.setArmPosture(s.arm);
  std::vector<double> depth;
  world.nodePenetrations(depth);
  ASSERT_EQ(depth.size(), world.nodePositions().size());
  const std::size_t centre = depth.size() / 2;  // the patch's middle node, on top of the axis
  EXPECT_NEAR(depth[centre], 0.1, 1e-6);
  EXPECT_NEAR(*std::max_element(depth.begin(), depth.end()), world.maxArmPenetration(), 1e-6);
  TorsoProxy torso;  // a box round the patch
  torso.W_T_trunk.translation() = Eigen::Vector3d(0.6, 0.0, 0.2);
  torso.trunk_half_extents = Eigen::Vector3d(0.2, 0.2, 0.3);
  torso.W_p_girdle_a = Eigen::Vector3d(0.0, 0.0, 2.0);
  torso.W_p_girdle_b = Eigen::Vector3d(0.1, 0.0, 2.0);
  torso.girdle_radius = 0.05;
  world.setTorso(torso);
  world.nodePenetrations(depth);
  EXPECT_NEAR(depth[centre], 0.2, 1e-6);  // 0.2 m inside the box's faces x and y, 0.3 in z
  EXPECT_NEAR(world.maxTorsoPenetration(), 0.2, 1e-6);
}

// The torso translated with a leaning person's shoulder: the box 5 cm further along x leaves the
// patch's middle node 5 cm less deep; back at offset 0 it is where setTorso put it.
TEST(ClothWorld, MoveTorsoTranslatesTheTrunkAndGirdle) {
  const Incline s = incline(0.0);
  Eigen::Isometry3d W_T_inside = s.W_T_patch;
  W_T_inside.translation().z() = 0.2;
  ClothWorld world(clothPatch(), patchMaterial(), W_T_inside, ClothWorldConfig{}, s.radii);
  world.moveTorso(Eigen::Vector3d(0.05, 0.0, 0.0));  // no torso yet: nothing
  EXPECT_FALSE(world.failed());
  EXPECT_EQ(world.maxTorsoPenetration(), 0.0);
  TorsoProxy torso;
  torso.W_T_trunk.translation() = Eigen::Vector3d(0.6, 0.0, 0.2);
  torso.trunk_half_extents = Eigen::Vector3d(0.2, 0.2, 0.3);
  torso.W_p_girdle_a = Eigen::Vector3d(0.0, 0.0, 2.0);
  torso.W_p_girdle_b = Eigen::Vector3d(0.1, 0.0, 2.0);
  torso.girdle_radius = 0.05;
  world.setTorso(torso);
  std::vector<double> depth;
  world.nodePenetrations(depth);
  const std::size_t centre = depth.size() / 2;
  const double x_centre = world.nodePositions()[centre].x();
  world.moveTorso(Eigen::Vector3d(0.05, 0.0, 0.0));
  world.nodePenetrations(depth);
  EXPECT_NEAR(depth[centre], std::min(0.2, 0.2 - std::abs(x_centre - 0.65)), 1e-6);
  EXPECT_LT(depth[centre], 0.2 - 1e-3);
  // the girdle (radius 5 cm) brought down through the middle node, the box away above
  const Eigen::Vector3d& x = world.nodePositions()[centre];
  world.moveTorso(Eigen::Vector3d(x.x() - 0.05, x.y(), x.z() - 2.0));
  world.nodePenetrations(depth);
  EXPECT_NEAR(depth[centre], 0.05, 1e-6);
  world.moveTorso(Eigen::Vector3d::Zero());
  world.nodePenetrations(depth);
  EXPECT_NEAR(depth[centre], 0.2, 1e-6);
  world.moveTorso(Eigen::Vector3d(std::nan(""), 0.0, 0.0));
  EXPECT_TRUE(world.failed());
}

TEST(ClothFriction, SledDragOverNormalLoadIsTheKineticCoefficient) {
  const Incline s = incline(0.0);
  const GarmentMaterial m = patchMaterial();
  GraspConfig grasp;
  grasp.grip_force = 100.0;  // no slip: the test is about the skin, not the fingers
  ClothWorld world(clothPatch(), m, s.W_T_patch, ClothWorldConfig{}, s.radii, grasp);
  world.setArmPosture(s.arm);
  // Hold the front edge (x = +0.05 of the patch), let it land, then pull it along the axis.
  Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
  W_T_grip.translation() = s.W_T_patch * Eigen::Vector3d(0.05, 0.0, 0.0);
  world.setGripperPose(W_T_grip);
  ASSERT_GE(world.grasp(0.052), 11);
  const double dt = world.config().dt;
  const int land = static_cast<int>(std::lround(0.2 / dt));
  const int pull = static_cast<int>(std::lround(1.0 / dt));
  Eigen::Vector3d F_grip = Eigen::Vector3d::Zero();  // gripper on cloth, mean of the last half
  Eigen::Vector3d F_body = Eigen::Vector3d::Zero();  // cloth on the "skin"
  Eigen::Vector3d F_momentum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i = 0; i < land + pull; ++i) {
    if (i >= land) {
      W_T_grip.translation() += 0.1 * dt * s.W_axis;  // 0.1 m/s
      world.setGripperPose(W_T_grip);
    }
    const ClothStepReport r = world.step();
    ASSERT_TRUE(r.ok) << world.failureReason();
    if (i >= land + pull / 2) {
      F_grip -= r.W_f_pull;
      F_body += r.W_f_arm + r.W_f_torso;
      F_momentum += r.W_f_body_momentum;
      ++n;
    }
  }
  F_grip /= n;
  F_body /= n;
  F_momentum /= n;
  const double weight = world.totalMass() * 9.81;
  const double mu_pull = F_grip.x() / (weight - F_grip.z());
  const double mu_contact = F_body.x() / -F_body.z();
  std::printf(
      "sled: weight %.4f N, drag %.4f N, mu from the pull %.3f, from the contact forces "
      "%.3f (mu_k %.2f); momentum check %.4f vs %.4f N\n",
      weight, F_grip.x(), mu_pull, mu_contact, m.mu_kinetic, F_momentum.norm(), F_body.norm());
  EXPECT_NEAR(mu_pull, m.mu_kinetic, 0.1 * m.mu_kinetic);
  EXPECT_NEAR(mu_contact, m.mu_kinetic, 0.1 * m.mu_kinetic);
  // Two readouts of the same force: the contacts' corrections and the cloth's momentum.
  EXPECT_LT((F_momentum - F_body).norm(), 0.02 * F_body.norm() + 1e-4);
}

// The sleeve on a bent, still arm (psi 100 deg), held at the top of its shirt body by a still
// gripper: after it has settled for 3 s it stays put (it crept 7.5 cm in 7 s without stiction).
// The drape takes a few seconds (the folds settle at 2-4 s, then under 0.1 mm per second): creep
// would keep going, settling dies out.
TEST(ClothFriction, HeldSleeveOnAStillArmStaysPut) {
  const GarmentPreset preset = GarmentPreset::long_soft_sleeve;
  SleeveParams params = sleeveParams(preset);
  params.target_nodes = 1250;
  const GarmentMesh mesh = makeSleeve(params, "long_soft_sleeve");
  ArmPosture arm;
  arm.p_s = Eigen::Vector3d(0.0, 0.0, 1.0);
  arm.p_e = arm.p_s + 0.253 * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d f =
      Eigen::AngleAxisd(80.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()) *
      Eigen::Vector3d::UnitX();
  arm.p_h = arm.p_e + 0.264 * f;
  // Ring round the forearm 8 cm past the elbow, the tube along the forearm and beyond the hand.
  Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
  W_T_garment.linear().col(0) = f;
  W_T_garment.linear().col(1) = Eigen::Vector3d::UnitZ().cross(f);
  W_T_garment.linear().col(2) = Eigen::Vector3d::UnitZ();
  W_T_garment.translation() = arm.p_e + 0.08 * f;
  ClothWorld world(mesh, materialPreset(preset), W_T_garment);
  world.setArmPosture(arm);
  Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
  W_T_grip.translation() =
      W_T_garment * Eigen::Vector3d(0.0, 0.0, params.r_armscye + params.body_width);
  world.setGripperPose(W_T_grip);
  ASSERT_GT(world.grasp(0.09), 3);
  const auto ringCentroid = [&] {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int v : world.armscyeRing()) {
      c += world.nodePositions()[static_cast<std::size_t>(v)];
    }
    return Eigen::Vector3d(c / static_cast<double>(world.armscyeRing().size()));
  };
  // The jersey preset drapes for about 4 s (folds settle at 2-4 s, then 0.00 mm/s): settle 3 s.
  const int second = static_cast<int>(std::lround(1.0 / world.config().dt));
  for (int i = 0; i < 3 * second; ++i) {
    ASSERT_TRUE(world.step().ok) << world.failureReason();
  }
  // The sleeve's nodes (those of untagged triangles, seam included) and the body's (the rest).
  std::vector<std::uint8_t> on_sleeve(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (mesh.armscye_tagged[i] == 0) {
      for (int v : mesh.triangles[i]) {
        on_sleeve[static_cast<std::size_t>(v)] = 1;
      }
    }
  }
  const auto partCentroid = [&](std::uint8_t part) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t v = 0; v < on_sleeve.size(); ++v) {
      if (on_sleeve[v] == part) {
        c += world.nodePositions()[v];
        ++n;
      }
    }
    return Eigen::Vector3d(c / std::max(1, n));
  };
  const Eigen::Vector3d ring0 = ringCentroid();
  const Eigen::Vector3d sleeve0 = partCentroid(1);
  const Eigen::Vector3d body0 = partCentroid(0);
  std::vector<double> sleeve_drift_per_s;
  Eigen::Vector3d sleeve_prev = sleeve0;
  for (int i = 0; i < 5 * second; ++i) {
    ASSERT_TRUE(world.step().ok) << world.failureReason();
    if ((i + 1) % second == 0) {
      sleeve_drift_per_s.push_back((partCentroid(1) - sleeve_prev).norm());
      sleeve_prev = partCentroid(1);
    }
  }
  const double ring_drift = (ringCentroid() - ring0).norm();
  const double sleeve_drift = (partCentroid(1) - sleeve0).norm();
  const double body_drift = (partCentroid(0) - body0).norm();
  std::printf(
      "held sleeve, 3 s to 8 s: seam centroid drifted %.1f mm, sleeve centroid %.1f mm (%.1f, "
      "%.1f, %.1f, %.1f, %.1f mm per second), shirt body %.1f mm, penetration %.1f mm\n",
      ring_drift * 1e3, sleeve_drift * 1e3, sleeve_drift_per_s[0] * 1e3,
      sleeve_drift_per_s[1] * 1e3, sleeve_drift_per_s[2] * 1e3, sleeve_drift_per_s[3] * 1e3,
      sleeve_drift_per_s[4] * 1e3, body_drift * 1e3, world.maxArmPenetration() * 1e3);
  EXPECT_LT(ring_drift, 0.01);
  EXPECT_LT(sleeve_drift, 0.01);
}

}  // namespace
}  // namespace armscye

namespace armscye {
namespace {

// The torso stops the shirt: the arm held out sideways (-y), the trunk's lateral face 4.7 cm
// medial of the shoulder joint, the gripper dragging the top of the shirt body from the elbow to
// 12 cm medial of the joint (near the neck), above the girdle. Without the torso the seam follows
// it into where the trunk would be; with it, the body lies on the girdle and the trunk's face and
// the seam's lower side stops at the trunk.
TEST(ClothWorld, TorsoStopsTheArmscyeAtTheShoulder) {
  SleeveParams params = sleeveParams(GarmentPreset::long_rigid_sleeve);
  params.target_nodes = 1250;
  const GarmentMesh mesh = makeSleeve(params, "long_rigid_sleeve");
  ArmPosture arm;
  arm.p_s = Eigen::Vector3d(0.0, 0.0, 1.0);
  arm.p_e = arm.p_s + Eigen::Vector3d(0.0, -0.253, 0.0);
  arm.p_h = arm.p_e + Eigen::Vector3d(0.0, -0.264, 0.0);
  const Eigen::Vector3d lateral(0.0, -1.0, 0.0);
  TorsoProxy torso;
  torso.W_T_trunk.translation() = arm.p_s + Eigen::Vector3d(0.0, 0.176, -0.204);
  torso.trunk_half_extents = Eigen::Vector3d(0.095, 0.129, 0.204);  // lateral face at y 0.047
  torso.W_p_girdle_a = arm.p_s;
  torso.W_p_girdle_b = arm.p_s + Eigen::Vector3d(0.0, 0.135, 0.0);
  torso.girdle_radius = 0.055;
  struct Run {
    double ring_y_max = 0.0;  // most medial seam node below the shoulders' height [m]
    double seam_y = 0.0;      // the seam's centroid, medial of the shoulder joint [m]
    double torso_depth = 0.0;
  };
  const auto run = [&](bool with_torso) {
    Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
    W_T_garment.linear().col(0) = lateral;  // tube towards the hand
    W_T_garment.linear().col(1) = Eigen::Vector3d::UnitZ().cross(lateral);
    W_T_garment.linear().col(2) = Eigen::Vector3d::UnitZ();
    W_T_garment.translation() = arm.p_e + 0.03 * lateral;
    ClothWorld world(mesh, materialPreset(GarmentPreset::long_rigid_sleeve), W_T_garment);
    world.setArmPosture(arm);
    if (with_torso) {
      world.setTorso(torso);
    }
    const double r_top = params.r_armscye + params.body_width;
    Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
    W_T_grip.translation() = W_T_garment * Eigen::Vector3d(0.0, 0.0, r_top);
    world.setGripperPose(W_T_grip);
    EXPECT_GT(world.grasp(0.09), 3);
    const Eigen::Vector3d start = W_T_grip.translation();
    const Eigen::Vector3d goal = arm.p_s + Eigen::Vector3d(0.0, 0.12, r_top);
    const double dt = world.config().dt;
    const int steps = static_cast<int>(std::lround(3.0 / dt));  // 2 s drag, 1 s rest
    Run out;
    for (int i = 0; i < steps; ++i) {
      const double u = std::min(1.0, (i + 1) * dt / 2.0);
      W_T_grip.translation() = start + u * (goal - start);
      world.setGripperPose(W_T_grip);
      EXPECT_TRUE(world.step().ok) << world.failureReason();
      out.torso_depth = std::max(out.torso_depth, world.maxTorsoPenetration());
    }
    out.ring_y_max = -1.0;
    for (int v : world.armscyeRing()) {  // below the shoulders' height: beside the trunk
      const Eigen::Vector3d& x = world.nodePositions()[static_cast<std::size_t>(v)];
      if (x.z() < arm.p_s.z()) {
        out.ring_y_max = std::max(out.ring_y_max, x.y());
      }
      out.seam_y += x.y() / static_cast<double>(world.armscyeRing().size());
    }
    return out;
  };
  const Run free = run(false);
  const Run body = run(true);
  std::printf(
      "torso: most medial seam node below the shoulder at y %.1f mm without the torso, %.1f mm "
      "with it (trunk face at 47 mm); seam centroid %.1f / %.1f mm medial of the shoulder joint; "
      "deepest node in the torso %.1f mm\n",
      free.ring_y_max * 1e3, body.ring_y_max * 1e3, free.seam_y * 1e3, body.seam_y * 1e3,
      body.torso_depth * 1e3);
  // Without the torso the drag takes the seam past where the trunk's face would be, by more
  // than the 1 cm it may rest beyond it with the torso (how far past depends on the sleeve's
  // fit: a roomier sleeve slides further over the shoulder sphere).
  constexpr double kFace = 0.047, kAtFace = 0.01;
  EXPECT_GT(free.ring_y_max, kFace + kAtFace);
  EXPECT_LT(body.ring_y_max, kFace + kAtFace);
  // The seam as a whole: dragged past the trunk's face without it, resting at it with it.
  EXPECT_GT(free.seam_y, kFace + kAtFace);
  EXPECT_LT(body.seam_y, kFace + kAtFace);
  EXPECT_LT(body.torso_depth, 0.005);
}

}  // namespace
}  // namespace armscye

namespace armscye {
namespace {

// The long sleeve hanging from a grasp at its held edge with 3 N on its cuff (about what a
// dressing pull puts on a sleeve, 10 N/m over its flat width): without tethers the links'
// sweep leaves it stretched past the fabric's EMT along straight lines from the gripper; with
// them no node ends farther than (1 + strain) x its rest distance over the cloth, and the
// tethers' pull still shows in the gripper's force and the momentum balance.
TEST(ClothTethers, CapAHangingSleevesStretchAndCountInTheGrippersPull) {
  const GarmentPreset preset = GarmentPreset::long_rigid_sleeve;
  SleeveParams params = sleeveParams(preset);
  params.target_nodes = 1250;
  const GarmentMesh mesh = makeSleeve(params, "long_rigid_sleeve");
  const std::vector<int> cuff = cuffNodes(mesh, params);
  ASSERT_GT(cuff.size(), 10u);
  const double load = 3.0;  // [N], down
  const RestDistanceGraph graph = makeRestDistanceGraph(mesh.vertices, mesh.triangles);
  struct Run {
    double worst_strain = 0.0;  // largest |x_i - w_j| / d_ij - 1 at the end
    double worst_d = 0.0;       // its rest distance [m]
    double pull = 0.0;          // mean |W_f_pull| over the last 0.2 s [N]
    double weight = 0.0;
    double momentum_gap = 0.0;  // largest |W_f_body_momentum| (no body: 0) [N]
    int grasped = 0;
  };
  const auto run = [&](double strain) {
    GarmentMaterial material = materialPreset(preset);
    material.tether_strain = strain;
    ClothWorld world(mesh, material, hangingPlacement());
    Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
    W_T_grip.translation() = Eigen::Vector3d(0.0, params.r_armscye + params.body_width, 0.0);
    world.setGripperPose(W_T_grip);
    Run out;
    out.grasped = world.grasp(0.1);
    const std::vector<int> grasped = world.graspedNodes();
    std::vector<Eigen::Vector3d> W_w;  // the gripper points: where the nodes were at the grasp
    for (int v : grasped) {
      W_w.push_back(world.nodePositions()[static_cast<std::size_t>(v)]);
    }
    world.setNodeForces(cuff, std::vector<Eigen::Vector3d>(
                                  cuff.size(), Eigen::Vector3d(0, 0, -load / cuff.size())));
    out.weight = world.totalMass() * 9.81;
    const int steps = static_cast<int>(std::lround(1.5 / world.config().dt));
    const int tail = static_cast<int>(std::lround(0.2 / world.config().dt));
    for (int i = 0; i < steps; ++i) {
      const ClothStepReport r = world.step();
      EXPECT_TRUE(r.ok) << world.failureReason();
      out.momentum_gap = std::max(out.momentum_gap, r.W_f_body_momentum.norm());
      if (i >= steps - tail) {
        out.pull += r.W_f_pull.norm() / tail;
      }
    }
    EXPECT_TRUE(world.slipEvents().empty());
    for (std::size_t j = 0; j < grasped.size(); ++j) {
      const std::vector<double> d = restGeodesicDistances(graph, grasped[j]);
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        if (std::find(grasped.begin(), grasped.end(), static_cast<int>(i)) != grasped.end() ||
            d[i] < 0.05) {
          continue;
        }
        const double e = (world.nodePositions()[i] - W_w[j]).norm() / d[i] - 1.0;
        if (e > out.worst_strain) {
          out.worst_strain = e;
          out.worst_d = d[i];
        }
      }
    }
    return out;
  };
  const double emt = 0.0914;  // the shirting's
  const Run free = run(0.0);
  const Run held = run(emt);
  std::printf(
      "tethers: worst straight-line strain from the gripper %.1f %% without (%.0f mm away at "
      "rest), %.1f %% with (cap %.1f %%); pull %.3f / %.3f N against weight + load %.3f N; "
      "momentum gap %.2g / "
      "%.2g N; %d nodes grasped\n",
      100 * free.worst_strain, 1e3 * free.worst_d, 100 * held.worst_strain, 100 * emt, free.pull,
      held.pull, held.weight + load, free.momentum_gap, held.momentum_gap, held.grasped);
  EXPECT_GT(free.worst_strain, emt + 0.01);  // the links alone overstretch it
  EXPECT_LT(held.worst_strain, emt + 1e-3);
  // At rest the gripper carries the weight and the load, tethers or not.
  EXPECT_NEAR(free.pull, free.weight + load, 0.05 * (free.weight + load));
  EXPECT_NEAR(held.pull, held.weight + load, 0.05 * (held.weight + load));
  // The balance closes to single-precision round-off, as without tethers; their 3 N would not.
  EXPECT_LT(held.momentum_gap, 1e-3 * (held.weight + load));
}

}  // namespace
}  // namespace armscye
