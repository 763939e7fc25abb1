// The judge on hand-made observations, without physics: each label from the numbers that
// define it, the order in which labels win, and the clocks (success hold, stall, settle).
#include "engine/episode/judge.hpp"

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
    judgeStart(state, 0.0);
  }
  Verdict at(double t, bool with_sample = true) {
    ob.t = t;
    sample.t = t;
    ob.sample = with_sample ? &sample : nullptr;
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
  EXPECT_DOUBLE_EQ(v.events[0].value, 1.9);
  b.sample.s_ring = 0.55;
  EXPECT_TRUE(b.at(0.3).events.empty());
}

TEST(Judge, SuccessMustHoldAndNeedsEveryCondition) {
  Bench b;
  b.sample.s_ring = 0.9;
  b.sample.s_ring_min = 0.7;
  b.sample.s_ring_max = 0.96;
  b.sample.winding = -0.8;
  b.sample.s_policy = 1.0;
  EXPECT_EQ(b.at(1.0).outcome, Outcome::running);  // the hold starts
  EXPECT_EQ(b.at(1.1).outcome, Outcome::running);
  // a sample that breaks the condition restarts the hold
  b.sample.winding = 0.3;
  EXPECT_EQ(b.at(1.15).outcome, Outcome::running);
  b.sample.winding = 0.8;
  EXPECT_EQ(b.at(1.2).outcome, Outcome::running);
  EXPECT_EQ(b.at(1.3).outcome, Outcome::running);
  EXPECT_EQ(b.at(1.4).outcome, Outcome::success);
  // a ring node still on the elbow arc is not success
  Bench c;
  c.sample.s_ring_min = 0.59;
  c.sample.s_ring_max = 0.99;
  c.sample.s_ring = 0.8;
  c.sample.winding = 1.0;
  c.sample.s_policy = 0.8;
  EXPECT_EQ(c.at(1.0).outcome, Outcome::running);
  EXPECT_EQ(c.at(1.5).outcome, Outcome::running);
}

TEST(Judge, StuckAtTheElbowAfterTheStallTimeWhileThePolicyLeads) {
  Bench b;
  b.sample.s_ring = 0.5;
  b.sample.s_policy = 0.7;  // the gripper leads the ring by 0.2
  EXPECT_EQ(b.at(0.5).outcome, Outcome::running);
  EXPECT_EQ(b.at(2.4).outcome, Outcome::running);
  b.sample.s_ring = 0.505;  // below stall_progress: no progress
  const Verdict v = b.at(2.5);
  EXPECT_EQ(v.outcome, Outcome::stuck_at_elbow);
  EXPECT_EQ(v.detail, "no ring progress for 2.0 s at the elbow (s = 0.505)");
  // progress resets the stall clock
  Bench c;
  c.sample.s_ring = 0.45;
  c.sample.s_policy = 0.7;
  c.at(0.5);
  c.sample.s_ring = 0.5;
  c.at(2.0);
  EXPECT_EQ(c.at(3.9).outcome, Outcome::running);
  EXPECT_EQ(c.at(4.0).outcome, Outcome::stuck_at_elbow);
  // not leading (the policy waits at the ring) is not a stall
  Bench d;
  d.sample.s_ring = 0.5;
  d.sample.s_policy = 0.55;
  d.at(0.5);
  EXPECT_EQ(d.at(3.0).outcome, Outcome::running);
}

TEST(Judge, AfterConvergenceAndSettleStoppedShortOrStuck) {
  Bench b;
  b.sample.s_ring = 0.8;
  b.sample.s_policy = 1.0;
  b.sample.winding = 0.2;
  b.ob.converged = true;
  b.ob.t_converged = 5.0;
  EXPECT_EQ(b.at(5.5).outcome, Outcome::running);
  const Verdict v = b.at(6.0);
  EXPECT_EQ(v.outcome, Outcome::stopped_short);
  EXPECT_EQ(v.detail, "the policy finished with the ring at s = 0.800, winding 0.20");
  Bench c;
  c.sample.s_ring = 0.62;  // within the arc's end + margin
  c.ob.converged = true;
  c.ob.t_converged = 5.0;
  c.at(4.9);
  EXPECT_EQ(c.at(6.0).outcome, Outcome::stuck_at_elbow);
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
