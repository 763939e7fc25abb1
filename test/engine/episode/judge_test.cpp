// The judge on hand-made observations, without physics: each label from the numbers that
// define it, the order in which labels win, and the clocks (the wait for rest, its cap, the
// elbow stall).
#include "engine/episode/judge.hpp"

#include <algorithm>

#include <gtest/gtest.h>

namespace armscye {
namespace {

struct Bench {
  OutcomeConfig oc;
  EpisodeLimits limits;
  JudgeState state;
  EpisodeSample sample;
  JudgeObservation ob;
  Bench() {
    ob.arc = {0.4, 0.6};
    ob.grasped_initial = 10;
    ob.grasped_now = 10;
    ob.dressing = true;
    sample.clearance = 0.05;
    sample.s_ring = 0.2;
    sample.s_ring_min = 0.1;
    sample.s_ring_max = 0.3;
    sample.s_policy = 0.25;
    sample.ring_speed_mps = 0.05;  // moving
    judgeStart(state, 0.0);
  }
  Verdict at(double t, bool with_sample = true) {
    ob.t = t;
    sample.t = t;
    ob.sample = with_sample ? &sample : nullptr;
    ob.latest = &sample;
    return judge(oc, limits, state, ob);
  }
};

TEST(Judge, RunningWhileNothingApplies) {
  Bench b;
  const Verdict v = b.at(0.5);
  EXPECT_EQ(v.outcome, Outcome::running);
  EXPECT_TRUE(v.events.empty());
}

TEST(Judge, SlipWhenTheGraspLosesItsFractionAndBeatsEverythingElse) {
  Bench b;
  b.ob.grasped_now = 6;  // 4 of 10 lost < 50 %
  EXPECT_EQ(b.at(0.1).outcome, Outcome::running);
  b.ob.grasped_now = 5;
  b.sample.clearance = -0.02;  // a collision in the same tick loses to the slip
  b.ob.last_slip_pull_N = 4.5;
  const Verdict v = b.at(0.2);
  EXPECT_EQ(v.outcome, Outcome::slip);
  ASSERT_EQ(v.events.size(), 1u);
  EXPECT_EQ(v.events[0].type, "slip");
  EXPECT_DOUBLE_EQ(v.events[0].value, 4.5);
  EXPECT_EQ(v.events[0].unit, "N");
  EXPECT_EQ(v.detail, "the cloth slipped from the gripper (5 of 10 nodes released)");
}

TEST(Judge, CollisionOnlyBeyondTheDepth) {
  Bench b;
  b.sample.clearance = -0.004;
  EXPECT_EQ(b.at(0.1).outcome, Outcome::running);
  b.sample.clearance = -0.006;
  const Verdict v = b.at(0.2);
  EXPECT_EQ(v.outcome, Outcome::collision);
  EXPECT_EQ(v.detail, "the gripper hit the arm (6.0 mm deep)");
  ASSERT_EQ(v.events.size(), 1u);
  EXPECT_NEAR(v.events[0].value, 6.0, 1e-9);
  EXPECT_EQ(v.events[0].unit, "mm");
  // only judged on a sample
  Bench c;
  c.sample.clearance = -0.05;
  EXPECT_EQ(c.at(0.2, false).outcome, Outcome::running);
}

TEST(Judge, ElbowPassageIsReportedOnceAtTheArcMiddle) {
  Bench b;
  b.sample.s_policy = 0.6;
  b.sample.s_ring = 0.49;
  EXPECT_TRUE(b.at(0.1).events.empty());
  b.sample.s_ring = 0.5;
  b.sample.psi = 1.9;
  const Verdict v = b.at(0.2);
  ASSERT_EQ(v.events.size(), 1u);
  EXPECT_EQ(v.events[0].type, "elbow_passage");
  // in the unit its text uses: degrees, not the sample's radians
  EXPECT_NE(v.events[0].detail.find("psi = 108.9 deg"), std::string::npos) << v.events[0].detail;
  EXPECT_DOUBLE_EQ(v.events[0].value, 1.9 * 180.0 / 3.14159265358979323846);
  EXPECT_EQ(v.events[0].unit, "deg");
  b.sample.s_ring = 0.55;
  EXPECT_TRUE(b.at(0.3).events.empty());
}

// A sample whose opening sits `from_elbow_m` up a 0.25 m upper arm (negative: the forearm).
void placeOpening(EpisodeSample& s, double from_elbow_m, bool encircles = true) {
  s.encircles = encircles;
  s.from_elbow_m = from_elbow_m;
  s.seam_gap_m = encircles ? 0.25 - from_elbow_m : 0.55;
  s.upper_arm_ratio = encircles ? std::clamp(from_elbow_m / 0.25, 0.0, 1.0) : 0.0;
  s.whole_arm_ratio = encircles ? (0.3 + std::clamp(from_elbow_m, -0.3, 0.25)) / 0.55 : 0.0;
  s.winding = encircles ? -1.0 : 0.1;
}

TEST(Judge, LabelFromCoverageAndEachThreshold) {
  const OutcomeConfig oc;  // success within 0.10 m of the shoulder, elbow region 0.06 m
  EpisodeSample s;
  // success: on the upper arm, the seam within success_seam_gap_m of the shoulder
  placeOpening(s, 0.16);  // gap 0.09
  Verdict v = labelFromCoverage(oc, s);
  EXPECT_EQ(v.outcome, Outcome::success);
  EXPECT_EQ(v.detail,
            "the opening encircles the upper arm 9.0 cm from the shoulder (upper-arm ratio 0.64, "
            "whole-arm ratio 0.84)");
  placeOpening(s, 0.15);  // gap exactly 0.10: still success
  EXPECT_EQ(labelFromCoverage(oc, s).outcome, Outcome::success);
  placeOpening(s, 0.14);  // gap 0.11: short of it, beyond the elbow region
  v = labelFromCoverage(oc, s);
  EXPECT_EQ(v.outcome, Outcome::stopped_short);
  EXPECT_EQ(v.detail,
            "the opening rests on the upper arm, 11.0 cm from the shoulder (upper-arm ratio 0.56, "
            "whole-arm ratio 0.80)");
  // stuck_at_elbow: within elbow_region_m of the elbow, either side
  placeOpening(s, 0.06);
  EXPECT_EQ(labelFromCoverage(oc, s).outcome, Outcome::stuck_at_elbow);
  placeOpening(s, -0.05);
  v = labelFromCoverage(oc, s);
  EXPECT_EQ(v.outcome, Outcome::stuck_at_elbow);
  EXPECT_EQ(v.detail,
            "the opening rests at the elbow, 5.0 cm below it (upper-arm ratio 0.00, whole-arm "
            "ratio 0.45)");
  placeOpening(s, 0.07);
  EXPECT_EQ(labelFromCoverage(oc, s).outcome, Outcome::stopped_short);
  placeOpening(s, -0.07);
  v = labelFromCoverage(oc, s);
  EXPECT_EQ(v.outcome, Outcome::stopped_short);
  EXPECT_NE(v.detail.find("on the forearm"), std::string::npos) << v.detail;
  // an opening that does not encircle the arm is never a success, wherever its numbers say
  placeOpening(s, 0.2, false);
  s.seam_gap_m = 0.0;
  v = labelFromCoverage(oc, s);
  EXPECT_EQ(v.outcome, Outcome::stopped_short);
  EXPECT_EQ(v.detail, "the opening does not encircle the arm (winding 0.10)");
  // the thresholds are the config's
  OutcomeConfig strict;
  strict.success_seam_gap_m = 0.05;
  strict.elbow_region_m = 0.2;
  placeOpening(s, 0.16);
  EXPECT_EQ(labelFromCoverage(strict, s).outcome, Outcome::stuck_at_elbow);
}

TEST(Judge, NoLabelWhileThePolicyRunsEvenWithTheSleeveOn) {
  Bench b;
  placeOpening(b.sample, 0.2);
  b.sample.ring_speed_mps = 0.0;
  b.sample.s_policy = 0.9;
  b.sample.s_ring = 0.9;
  for (double t = 1.0; t < 10.0; t += 0.5)
    EXPECT_EQ(b.at(t).outcome, Outcome::running) << t;
}

TEST(Judge, AfterConvergenceTheLabelWaitsForRest) {
  Bench b;
  placeOpening(b.sample, 0.2);
  b.sample.s_ring = 0.8;
  b.sample.s_policy = 1.0;
  b.ob.converged = true;
  b.ob.t_converged = 5.0;
  // the ring still climbs: no label however long (within the cap)
  for (double t = 5.0; t < 8.0; t += 0.25)
    EXPECT_EQ(b.at(t).outcome, Outcome::running) << t;
  // it slows below rest_speed_mps: rest_hold_s later the label is read
  b.sample.ring_speed_mps = 0.0015;
  EXPECT_EQ(b.at(8.0).outcome, Outcome::running);
  EXPECT_EQ(b.at(8.3).outcome, Outcome::running);
  // a sample above the rest speed restarts the hold
  b.sample.ring_speed_mps = 0.0021;
  EXPECT_EQ(b.at(8.4).outcome, Outcome::running);
  b.sample.ring_speed_mps = 0.001;
  EXPECT_EQ(b.at(8.5).outcome, Outcome::running);
  EXPECT_EQ(b.at(8.9).outcome, Outcome::running);
  const Verdict v = b.at(9.0);
  EXPECT_EQ(v.outcome, Outcome::success);
  EXPECT_TRUE(v.at_rest);
  EXPECT_FALSE(v.not_at_rest);
  EXPECT_DOUBLE_EQ(v.t_rest_s, 8.5);
  EXPECT_EQ(v.detail,
            "at rest 3.50 s after the policy converged: the opening encircles the upper arm "
            "5.0 cm from the shoulder (upper-arm ratio 0.80, whole-arm ratio 0.91)");
  // samples from before the convergence do not count towards the rest
  Bench c;
  c.sample.ring_speed_mps = 0.0;
  placeOpening(c.sample, -0.2);
  c.at(4.0);
  c.at(4.9);
  c.ob.converged = true;
  c.ob.t_converged = 5.0;
  EXPECT_EQ(c.at(5.0).outcome, Outcome::running);
  EXPECT_EQ(c.at(5.4).outcome, Outcome::running);
  const Verdict w = c.at(5.5);
  EXPECT_EQ(w.outcome, Outcome::stopped_short);
  EXPECT_TRUE(w.at_rest);
}

TEST(Judge, TheWaitForRestIsCapped) {
  Bench b;
  placeOpening(b.sample, 0.02);
  b.sample.ring_speed_mps = 0.03;
  b.ob.converged = true;
  b.ob.t_converged = 5.0;
  EXPECT_EQ(b.at(10.99).outcome, Outcome::running);
  const Verdict v = b.at(11.0);  // settle_max_s = 6
  EXPECT_EQ(v.outcome, Outcome::stuck_at_elbow);
  EXPECT_TRUE(v.not_at_rest);
  EXPECT_FALSE(v.at_rest);
  EXPECT_EQ(v.detail,
            "not at rest 6.0 s after the policy converged (ring 30.0 mm/s): the opening rests at "
            "the elbow, 2.0 cm above it (upper-arm ratio 0.08, whole-arm ratio 0.58)");
  // quiet, but not for long enough when the cap comes
  Bench q;
  placeOpening(q.sample, 0.2);
  q.sample.ring_speed_mps = 0.03;
  q.ob.converged = true;
  q.ob.t_converged = 5.0;
  q.at(10.7);
  q.sample.ring_speed_mps = 0.001;
  EXPECT_EQ(q.at(10.8).outcome, Outcome::running);
  const Verdict qv = q.at(11.0);
  EXPECT_TRUE(qv.not_at_rest);
  EXPECT_EQ(qv.detail.rfind("not at rest 6.0 s after the policy converged (quiet for 0.20 of "
                            "0.50 s): the opening encircles",
                            0),
            0u)
      << qv.detail;
  // the time limit ends the wait too, labelled from the latest sample
  Bench c;
  placeOpening(c.sample, 0.2);
  c.sample.ring_speed_mps = 0.03;
  c.ob.converged = true;
  c.ob.t_converged = 18.0;
  c.at(19.99);
  const Verdict t = c.at(20.0, false);
  EXPECT_EQ(t.outcome, Outcome::success);
  EXPECT_TRUE(t.not_at_rest);
  EXPECT_EQ(t.detail.rfind("time limit 20.0 s reached before the cloth came to rest: ", 0), 0u)
      << t.detail;
}

TEST(Judge, AStallAtTheElbowIsAnEventNotAnEnd) {
  Bench b;
  b.state.elbow_passed = true;  // only the stall's events
  b.sample.s_ring = 0.5;
  b.sample.s_policy = 0.7;  // the gripper leads the ring by 0.2
  EXPECT_TRUE(b.at(0.5).events.empty());
  EXPECT_TRUE(b.at(2.4).events.empty());
  b.sample.s_ring = 0.505;  // below stall_progress: no progress
  const Verdict v = b.at(2.5);
  EXPECT_EQ(v.outcome, Outcome::running);
  ASSERT_EQ(v.events.size(), 1u);
  EXPECT_EQ(v.events[0].type, "elbow_stall");
  EXPECT_EQ(v.events[0].detail, "no ring progress for 2.0 s at the elbow (s = 0.505)");
  EXPECT_TRUE(b.at(5.0).events.empty());  // once
  // progress resets the stall clock
  Bench c;
  c.state.elbow_passed = true;
  c.sample.s_ring = 0.45;
  c.sample.s_policy = 0.7;
  c.at(0.5);
  c.sample.s_ring = 0.5;
  c.at(2.0);
  EXPECT_TRUE(c.at(3.9).events.empty());
  EXPECT_EQ(c.at(4.0).events.size(), 1u);
  // not leading (the policy waits at the ring) is not a stall
  Bench d;
  d.state.elbow_passed = true;
  d.sample.s_ring = 0.5;
  d.sample.s_policy = 0.55;
  d.at(0.5);
  EXPECT_TRUE(d.at(3.0).events.empty());
}

TEST(Judge, TimeoutOnEveryTickAndNoStallBeforeDressing) {
  Bench b;
  b.ob.dressing = false;
  b.sample.s_ring = 0.5;
  b.sample.s_policy = 0.9;
  EXPECT_EQ(b.at(10.0).outcome, Outcome::running);
  const Verdict v = b.at(20.0, false);
  EXPECT_EQ(v.outcome, Outcome::timeout);
  EXPECT_EQ(v.detail, "time limit 20.0 s reached");
}

}  // namespace
}  // namespace armscye
