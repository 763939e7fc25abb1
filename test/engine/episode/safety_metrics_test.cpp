// Safety metrics: the peak and the time above a threshold of synthetic sample sequences, the
// shoulder and elbow torque magnitudes of a joint torque, and the arm model's external joint
// torque under a known hand force (the load the metrics read).
#include "engine/episode/safety_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "controllers/arm_model.hpp"
#include "engine/sim/human_arm.hpp"

namespace armscye {
namespace {

TEST(PeakAndTimeAbove, SyntheticSequenceGivesKnownPeakAndTimeAbove) {
  // 10 ms samples; the values above 10 are the samples at 0.03, 0.04 and 0.07 s: each stands for
  // the 10 ms before it, so 30 ms above; the peak is 14.
  PeakAndTimeAbove m(10.0);
  const std::vector<double> v = {0.0, 4.0, 9.0, 12.0, 14.0, 10.0, 8.0, 11.0, 3.0};
  for (std::size_t k = 0; k < v.size(); ++k)
    m.add(0.01 * static_cast<double>(k), v[k]);
  EXPECT_DOUBLE_EQ(m.peak(), 14.0);
  EXPECT_NEAR(m.timeAbove_s(), 0.03, 1e-12);  // 10.0 at 0.05 s is not above
  EXPECT_EQ(m.threshold(), 10.0);
}

TEST(PeakAndTimeAbove, UnevenIntervalsAndRepeatedInstants) {
  PeakAndTimeAbove m(1.0);
  m.add(0.0, 5.0);  // the first sample stands for no time, however high
  EXPECT_EQ(m.timeAbove_s(), 0.0);
  EXPECT_EQ(m.peak(), 5.0);
  m.add(0.5, 2.0);   // + 0.5 s
  m.add(0.5, 3.0);   // the same instant again (an episode's last sample): nothing
  m.add(0.25, 3.0);  // earlier than the last: nothing, and the clock stays at 0.5
  m.add(2.0, 0.5);   // below
  m.add(2.1, 7.0);   // + 0.1 s
  EXPECT_NEAR(m.timeAbove_s(), 0.6, 1e-12);
  EXPECT_EQ(m.peak(), 7.0);
}

TEST(PeakAndTimeAbove, WithoutSamplesEverythingIsZero) {
  const PeakAndTimeAbove m(1.0);
  EXPECT_EQ(m.peak(), 0.0);
  EXPECT_EQ(m.timeAbove_s(), 0.0);
  // the default threshold is never exceeded
  PeakAndTimeAbove never;
  never.add(0.0, 1e300);
  never.add(1.0, 1e300);
  EXPECT_EQ(never.timeAbove_s(), 0.0);
  EXPECT_EQ(never.peak(), 1e300);
}

TEST(SafetyMetrics, TorqueMagnitudesPairTheJointsOfEachJoint) {
  const Eigen::Vector4d tau(3.0, -4.0, 0.6, 0.8);
  EXPECT_DOUBLE_EQ(shoulderTorqueNm(tau), 5.0);
  EXPECT_DOUBLE_EQ(elbowTorqueNm(tau), 1.0);
}

TEST(SafetyMetrics, DefaultThresholdsAreTheDocumentedOnes) {
  const SafetyThresholds t;
  EXPECT_EQ(t.pull_N, 10.0);              // a dressing test rig's stop
  EXPECT_EQ(t.wrist_force_N, 140.0);      // ISO/TS 15066 hands and fingers, quasi-static
  EXPECT_EQ(t.shoulder_torque_Nm, 6.75);  // 15 % of 45 N m
  EXPECT_EQ(t.elbow_torque_Nm, 4.5);      // 15 % of 30 N m
}

// The metric reads the arm's tau_ext; for a force at the hand it is J^T f, i.e. per joint the
// moment of f about that joint's axis: a force normal to the arm plane at the hand of an arm bent
// at the elbow loads the elbow by |f| times the forearm and the shoulder by the moment about the
// shoulder's axis in the plane (beta: the axis normal to the upper arm).
TEST(SafetyMetrics, ArmExternalTorqueOfAHandForceIsItsMomentAboutTheJoints) {
  ArmPosture p;  // psi = 90 deg in the horizontal plane z = 1 m
  p.p_s = Eigen::Vector3d(0.0, 0.0, 1.0);
  p.p_e = Eigen::Vector3d(0.3, 0.0, 1.0);
  p.p_h = Eigen::Vector3d(0.3, 0.25, 1.0);
  const ArmModel kin = makeArmModel(p);
  HumanArmConfig cfg;
  cfg.body.l_upper = 0.3;
  cfg.body.l_fore = 0.25;
  cfg.behaviour.mode = HumanMode::static_arm;
  const HumanArmModel model = makeHumanArmModel(kin, inverseKinematics(kin, p), cfg);
  HumanArmState state = makeHumanArmState(model);
  HumanArmInput in;
  const double f = 8.0;
  in.W_f_hand = Eigen::Vector3d(0.0, 0.0, f);  // normal to the arm plane
  stepHumanArm(model, state, in);
  // elbow: the whole moment |(p_h - p_e) x f| = 0.25 f lies on the elbow's out-of-plane axis
  EXPECT_NEAR(elbowTorqueNm(state.tau_ext), 0.25 * f, 1e-9);
  // shoulder: M = (p_h - p_s) x f = f (0.25, -0.3, 0); its part about the upper arm (x, 0.25 f)
  // is no joint of the 4-DOF shoulder; the part normal to it (0.3 f) is beta's
  EXPECT_NEAR(shoulderTorqueNm(state.tau_ext), 0.3 * f, 1e-9);
}

}  // namespace
}  // namespace armscye
