// Closed-loop episodes judged by the physics: a straight arm dresses, a tiny grasp limit slips,
// a path forced through the arm is vetoed by FCL before contact, and a static arm bent to
// 70 deg with the inner path does not succeed. Coarse sleeves keep the suite quick.
#include "engine/episode/episode.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "engine/episode/safety_metrics.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/episode/sleeve_coverage.hpp"

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

Scenario knotScenario(double psi_deg, const std::string& extra, const std::string& knots,
                      double duration_s = 12.0) {
  return parseScenario("format_version: 1\nposture: {elbow_angle_deg: " + std::to_string(psi_deg) +
                           "}\nhuman: {mode: static}\ninteractive: {stretch: false}\n"
                           "garment: {nodes: 600}\nlimits: {duration_s: " +
                           std::to_string(duration_s) + "}\n" + extra +
                           "policy:\n  type: knot-path\n  knots: " + knots + "\n",
                       "test.yaml", ".");
}

const std::string kStraight = "{s: [0], delta_l_m: [0], delta_theta_deg: [0]}";

EpisodeResult run(const Scenario& s) {
  Episode e(s, makePolicy(s));
  return e.run();
}

bool hasEvent(const EpisodeResult& r, const std::string& type) {
  for (const EpisodeEvent& e : r.events)
    if (e.type == type)
      return true;
  return false;
}

TEST(Episode, StraightArmWithLongRigidSleeveSucceeds) {
  const EpisodeResult r = run(knotScenario(175.0, "", kStraight));
  std::printf("straight arm: %s (%s), ring %.3f, path %.3f m\n", outcomeName(r.outcome).c_str(),
              r.detail.c_str(), r.metrics.progress_final, r.metrics.path_length_m);
  EXPECT_EQ(r.outcome, Outcome::success) << r.detail;
  EXPECT_TRUE(hasEvent(r, "elbow_passage"));
  EXPECT_GT(r.metrics.min_clearance_m, 0.0);
  // the label is read from the coverage after the policy converged, at rest or at the cap
  const EpisodeMetrics& m = r.metrics;
  std::printf(
      "  upper-arm ratio %.3f, whole %.3f, seam gap %.3f m, ring %.4f m/s, rest %.2f s%s, "
      "penetration max %.4f p99 %.4f m, gripper to plan end %.4f m\n",
      m.upper_arm_ratio_final, m.whole_arm_ratio_final, m.seam_gap_final_m, m.ring_speed_final_mps,
      m.time_to_rest_s.value_or(-1.0), m.not_at_rest ? " (not at rest)" : "", m.penetration_max_m,
      m.penetration_p99_m, m.gripper_path_end_gap_m.value_or(-1.0));
  EXPECT_TRUE(hasEvent(r, "policy_converged"));
  EXPECT_TRUE(m.encircles_final);
  EXPECT_LE(m.seam_gap_final_m, OutcomeConfig{}.success_seam_gap_m);
  EXPECT_NE(m.time_to_rest_s.has_value(), m.not_at_rest);
  if (m.time_to_rest_s) {
    EXPECT_GE(*m.time_to_rest_s, 0.0);
  }
  EXPECT_GE(m.after_converged[0].t_s, 0.0);           // the +0 s snapshot is always reached
  ASSERT_TRUE(m.gripper_path_end_gap_m.has_value());  // the policy converged
  EXPECT_GE(*m.gripper_path_end_gap_m, 0.0);
  EXPECT_LE(m.penetration_p99_m, m.penetration_max_m);
}

// A compliant arm stretched by robot I takes a new posture, so the path's end moves with the
// estimate; the gripper still ends at the end of the path it follows, off by what the cloth's pull
// deflects the dressing impedance. (Measured against the plan drawn at the start, the main job's
// gripper ended 65 mm away.)
TEST(Episode, StretchedArmMovesThePathEndAndTheGripperReachesIt) {
  const Scenario sc = parseScenario(
      "format_version: 1\nposture: {elbow_angle_deg: 100}\nhuman: {mode: compliant}\n"
      "interactive: {stretch: true}\ngarment: {nodes: 600}\nlimits: {duration_s: 12}\n"
      "policy:\n  type: knot-path\n  knots: " +
          kStraight + "\n",
      "test.yaml", ".");
  const EpisodeResult r = run(sc);
  const EpisodeMetrics& m = r.metrics;
  ASSERT_TRUE(hasEvent(r, "policy_converged")) << r.detail;
  const double k_trans = sc.controller.dressing.stiffness(0, 0);
  const EpisodeSample& last = r.samples.back();
  std::printf(
      "stretched arm: psi %.1f -> %.1f deg, path end moved %.4f m, gripper to it %.4f m, "
      "pull %.2f N / %.0f N/m = %.4f m\n",
      m.psi_initial_deg, m.psi_final_deg, m.path_end_shift_m.value_or(-1.0),
      m.gripper_path_end_gap_m.value_or(-1.0), last.W_f_pull.norm(), k_trans,
      last.W_f_pull.norm() / k_trans);
  EXPECT_GT(m.psi_final_deg, m.psi_initial_deg + 5.0);  // the stretch opened the elbow
  ASSERT_TRUE(m.path_end_shift_m && m.gripper_path_end_gap_m);
  EXPECT_GT(*m.path_end_shift_m, 0.01);
  EXPECT_LE(*m.gripper_path_end_gap_m, last.W_f_pull.norm() / k_trans + 0.005);
}

TEST(Episode, RecorderSamplesCoverageSpeedAndPenetrationOfTheScene) {
  const Scenario sc = knotScenario(150.0, "", kStraight, 1.0);
  Episode e(sc, makePolicy(sc));
  // Oracle: the sample equals the geometry functions applied to the scene at the sample's time.
  const auto check = [&](const char* when) {
    const EpisodeSample& s = e.result().samples.back();
    ASSERT_DOUBLE_EQ(s.t, e.scene().time()) << when;
    const ClothWorld& cloth = *e.scene().cloth();
    std::vector<Eigen::Vector3d> scratch;
    const SleeveCoverage c = sleeveCoverage(e.scene().groundTruth(), cloth.nodePositions(),
                                            cloth.armscyeRing(), sc.outcome.min_winding, scratch);
    EXPECT_EQ(s.encircles, c.encircles) << when;
    EXPECT_DOUBLE_EQ(s.upper_arm_ratio, c.upper_arm_ratio) << when;
    EXPECT_DOUBLE_EQ(s.whole_arm_ratio, c.whole_arm_ratio) << when;
    EXPECT_DOUBLE_EQ(s.seam_gap_m, c.seam_gap_m) << when;
    EXPECT_DOUBLE_EQ(s.from_elbow_m, c.from_elbow_m) << when;
    double deepest = 0.0;
    for (const Eigen::Vector3d& x : cloth.nodePositions())
      deepest =
          std::max(deepest, armPenetration(e.scene().groundTruth(), sc.scene.arm_body.radii, x));
    EXPECT_DOUBLE_EQ(s.penetration_m, deepest) << when;
  };
  check("start");
  EXPECT_DOUBLE_EQ(e.result().samples.back().ring_speed_mps, 0.0);  // nothing to compare with
  // the sleeve starts off the arm, beyond the hand: nothing dressed
  EXPECT_DOUBLE_EQ(e.result().samples.back().whole_arm_ratio, 0.0);
  while (e.scene().time() < 0.6 - 1e-9)
    e.step();
  check("0.6 s");
  const std::vector<EpisodeSample>& v = e.result().samples;
  ASSERT_GT(v.size(), 26u);
  // the speed: the centroid's displacement over the 0.25 s window
  const EpisodeSample& now = v.back();
  const EpisodeSample& then = v[v.size() - 26];
  EXPECT_NEAR(now.ring_speed_mps, (now.W_c_ring - then.W_c_ring).norm() / (now.t - then.t), 1e-12);
}

TEST(Episode, SafetyMetricsReadTheSoftHandAndTheArmsLoadAndOnlyObserve) {
  // A compliant arm stretched by robot I: the soft hand pulls and loads the joints.
  const auto scenario = [&](const std::string& safety) {
    return parseScenario(
        "format_version: 1\nposture: {elbow_angle_deg: 100}\n"
        "human: {mode: compliant}\ninteractive: {stretch: true}\n"
        "garment: {nodes: 600}\nlimits: {duration_s: 0.6}\n" +
            safety + "policy:\n  type: knot-path\n  knots: " + kStraight + "\n",
        "test.yaml", ".");
  };
  const Scenario sc = scenario("safety: {wrist_force_N: 3, shoulder_torque_Nm: 0.5}\n");
  Episode e(sc, makePolicy(sc));
  // Oracle: each sample is the scene's soft-hand force and the arm's tau_ext at its time.
  while (e.step()) {
    const EpisodeSample& s = e.result().samples.back();
    if (s.t != e.scene().time())
      continue;
    ASSERT_EQ(s.wrist_force_N, e.scene().lastReport().soft_hand.W_f_on_hand.norm());
    ASSERT_EQ(s.shoulder_torque_Nm, shoulderTorqueNm(e.scene().human().tau_ext));
    ASSERT_EQ(s.elbow_torque_Nm, elbowTorqueNm(e.scene().human().tau_ext));
  }
  const EpisodeResult& r = e.result();
  // Oracle: the peaks and times above recomputed from the samples.
  PeakAndTimeAbove wrist(3.0), shoulder(0.5), elbow(SafetyThresholds{}.elbow_torque_Nm);
  for (const EpisodeSample& s : r.samples) {
    wrist.add(s.t, s.wrist_force_N);
    shoulder.add(s.t, s.shoulder_torque_Nm);
    elbow.add(s.t, s.elbow_torque_Nm);
  }
  const EpisodeMetrics& m = r.metrics;
  std::printf("stretch 0.6 s: wrist %.2f N (%.2f s > 3 N), shoulder %.3f N m, elbow %.3f N m\n",
              m.peak_wrist_force_N, m.wrist_force_time_above_s, m.peak_shoulder_torque_Nm,
              m.peak_elbow_torque_Nm);
  EXPECT_EQ(m.peak_wrist_force_N, wrist.peak());
  EXPECT_EQ(m.wrist_force_time_above_s, wrist.timeAbove_s());
  EXPECT_EQ(m.peak_shoulder_torque_Nm, shoulder.peak());
  EXPECT_EQ(m.shoulder_torque_time_above_s, shoulder.timeAbove_s());
  EXPECT_EQ(m.peak_elbow_torque_Nm, elbow.peak());
  EXPECT_EQ(m.elbow_torque_time_above_s, elbow.timeAbove_s());
  EXPECT_GT(m.peak_wrist_force_N, 0.0);  // the stretch pulls the hand
  EXPECT_GT(m.peak_elbow_torque_Nm, 0.0);
  // The thresholds only observe: the default ones give the same physics and peaks.
  const EpisodeResult d = run(scenario(""));
  EXPECT_EQ(d.state_hash, r.state_hash);
  EXPECT_EQ(d.metrics.peak_wrist_force_N, m.peak_wrist_force_N);
  EXPECT_EQ(d.metrics.wrist_force_time_above_s, 0.0);  // 140 N: far above a stretch
  EXPECT_GT(m.wrist_force_time_above_s, 0.0);          // 3 N: a stretch pulls harder
}

TEST(Episode, TinyGraspLimitSlips) {
  const EpisodeResult r = run(knotScenario(175.0, "grasp: {grip_force_N: 0.05}\n", kStraight));
  EXPECT_EQ(r.outcome, Outcome::slip) << r.detail;
  EXPECT_TRUE(hasEvent(r, "slip_start"));
}

TEST(Episode, PathThroughTheArmIsVetoedBeforeContact) {
  // l is driven to zero (the arm's axis) by s = 0.3
  const EpisodeResult r =
      run(knotScenario(150.0, "", "{s: [0, 0.3], delta_l_m: [0, -0.3], delta_theta_deg: [0, 0]}"));
  EXPECT_EQ(r.outcome, Outcome::collision) << r.detail;
  EXPECT_TRUE(hasEvent(r, "lookahead_veto"));
  // vetoed before execution: the executed gripper never touched the arm
  EXPECT_GT(r.metrics.min_clearance_m, 0.0);
}

TEST(Episode, StaticArmAt70DegWithInnerPathDoesNotSucceed) {
  // The inner path: the gripper turns 90 deg about the progress curve towards the arc centre
  // (the inside of the bend, worked out from the dressing frame) while it passes the elbow.
  // What the twin does instead of getting stuck: at 70 deg the inside of the bend is so narrow
  // that FCL's look-ahead vetoes the path near the shoulder (label collision) before the ring
  // reaches the elbow. Either way it must not succeed, and it must not blow up.
  const Scenario probe = knotScenario(70.0, "", kStraight);
  const std::shared_ptr<const SceneModel> model = buildSceneModel(probe.scene);
  const DressingFrame f = makeDressingFrame(model->W_posture0, Eigen::Vector3d::UnitZ());
  const double s_mid = elbowArcProgress(f).middle();
  const Eigen::Vector3d inner_dir = (f.c - curvePoint(f, s_mid)).normalized();
  // theta of a point displaced towards the arc centre
  const Eigen::Vector3d x_c = curvePoint(f, s_mid);
  const double theta_inner = toDressingCoordinate(f, x_c + 0.08 * inner_dir).theta;
  const DressingCoordinate start = toDressingCoordinate(f, model->W_p_grasp0);
  const double d = std::remainder(theta_inner - start.theta, 2 * kPi) * 180.0 / kPi;
  char knots[256];
  std::snprintf(
      knots, sizeof knots,
      "{s: [0, 0.2, 0.8, 1], delta_l_m: [0, 0, 0, 0], delta_theta_deg: [0, %.1f, %.1f, 0]}", d, d);
  const EpisodeResult r = run(knotScenario(70.0, "", knots));
  std::printf("static 70 deg, inner path (dtheta %.1f deg): %s (%s)\n", d,
              outcomeName(r.outcome).c_str(), r.detail.c_str());
  EXPECT_NE(r.outcome, Outcome::success) << r.detail;
  EXPECT_NE(r.outcome, Outcome::physics_failure) << r.detail;
}

TEST(Episode, SameScenarioSameHash) {
  const Scenario s = knotScenario(150.0, "", kStraight, 0.6);
  const EpisodeResult a = run(s);
  const EpisodeResult b = run(s);
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(outcomeName(a.outcome), "timeout");
}

}  // namespace
}  // namespace armscye
