#include "engine/sim/human_arm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

// Allocation counter: the 1 kHz tick must not touch the heap.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load())
    ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
// new and delete are replaced as a pair (malloc/free); GCC cannot see that across inlining
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop
#include "test/nothrow_new.hpp"

namespace armscye {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Mannequin arm raised forward, upper arm tilted 20 deg down, forearm bent to psi = 90 deg
// and pointing up-inwards: the arm plane is neither horizontal nor vertical.
ArmPosture initialPosture() {
  ArmPosture p;
  p.p_s = {0.1, -0.2, 1.3};
  const Eigen::Vector3d u(std::cos(20 * kDeg), 0.0, -std::sin(20 * kDeg));
  const Eigen::Vector3d f = Eigen::Vector3d(0.0, 0.8, 0.6).cross(u).cross(u).normalized();
  p.p_e = p.p_s + 0.253 * u;
  p.p_h = p.p_e + 0.264 * (-f);
  return p;
}

struct Fixture {
  HumanArmModel model;
  ArmAngles q0;
};

Fixture makeFixture(const HumanArmConfig& config = {}) {
  const ArmPosture p = initialPosture();
  const ArmModel kin = makeArmModel(p);
  const ArmAngles q0 = inverseKinematics(kin, p);
  return {makeHumanArmModel(kin, q0, config), q0};
}

void run(const HumanArmModel& m, HumanArmState& s, const HumanArmInput& in, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / m.dt));
  for (int i = 0; i < n; ++i)
    stepHumanArm(m, s, in);
}

TEST(HumanArm, InitialPostureIsNinetyDegrees) {
  const Fixture fx = makeFixture();
  EXPECT_NEAR(elbowAngle(initialPosture()), 90 * kDeg, 1e-9);
  EXPECT_NEAR(elbowAngle(fx.q0), 90 * kDeg, 1e-9);
}

TEST(HumanArm, KdlChainReproducesArmModelKinematics) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.3, 1.3);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    // random shoulder, random chart (R_ref from a random bent posture)
    ArmPosture p;
    p.p_s = {coord(rng), coord(rng), coord(rng)};
    p.p_e = p.p_s + 0.253 * Eigen::Vector3d(coord(rng), coord(rng), coord(rng)).normalized();
    p.p_h = p.p_e + 0.264 * Eigen::Vector3d(coord(rng), coord(rng), coord(rng)).normalized();
    const ArmModel kin = makeArmModel(p);
    HumanArmConfig config;
    config.limits.q_min.setConstant(-1.4);
    config.limits.q_max.setConstant(1.4);
    const HumanArmModel m = makeHumanArmModel(kin, ArmAngles::Zero(), config);
    for (int k = 0; k < 20; ++k) {
      const ArmAngles q(angle(rng), angle(rng), angle(rng), angle(rng));
      const ArmPosture a = forwardKinematics(kin, q);
      const ArmPosture b = kdlForwardKinematics(m, q);
      EXPECT_LT((a.p_s - b.p_s).norm(), 1e-9);
      EXPECT_LT((a.p_e - b.p_e).norm(), 1e-9);
      EXPECT_LT((a.p_h - b.p_h).norm(), 1e-9);
      // and the KDL hand Jacobian equals the analytic one of arm_model
      const Eigen::Matrix<double, 6, 4> J = kdlHandJacobian(m, q);
      EXPECT_LT((J.topRows<3>() - handJacobian(kin, q)).norm(), 1e-9);
    }
  }
}

double potentialEnergy(const HumanArmModel& m, const ArmAngles& q) {
  const ArmComPositions c = comPositions(m, q);
  return -m.W_gravity.dot(m.body.upper_arm.mass * c.upper_arm + m.body.forearm.mass * c.forearm +
                          m.body.hand.mass * c.hand);
}

TEST(HumanArm, GravityTorqueIsGradientOfPotential) {
  const Fixture fx = makeFixture();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  for (int k = 0; k < 20; ++k) {
    const ArmAngles q = fx.q0 + ArmAngles(d(rng), d(rng), d(rng), d(rng));
    const Eigen::Vector4d G = armDynamics(fx.model, q, Eigen::Vector4d::Zero()).g;
    for (int i = 0; i < 4; ++i) {
      const double h = 1e-6;
      ArmAngles qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const double d_V = (potentialEnergy(fx.model, qp) - potentialEnergy(fx.model, qm)) / (2 * h);
      EXPECT_NEAR(G[i], d_V, 1e-6) << "joint " << i;
    }
  }
  // and it is not trivially zero: the raised arm pulls the shoulder down
  EXPECT_GT(armDynamics(fx.model, fx.q0, Eigen::Vector4d::Zero()).g.norm(), 1.0);
}

TEST(HumanArm, MassMatrixIsSymmetricPositiveDefinite) {
  const Fixture fx = makeFixture();
  const Eigen::Matrix4d M = armDynamics(fx.model, fx.q0, Eigen::Vector4d::Zero()).M;
  EXPECT_LT((M - M.transpose()).norm(), 1e-12);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

// Largest energy error over a 0.4 s free swing at time step dt.
double freeSwingEnergyDrift(double dt) {
  // no muscles, no support, no damping: M, C and G must agree for energy to be kept
  HumanArmConfig config;
  config.behaviour.stiffness.setZero();
  config.behaviour.damping.setZero();
  config.behaviour.support_fraction = 0.0;
  config.limits.q_min.setConstant(-10.0);
  config.limits.q_max.setConstant(10.0);
  config.dt = dt;
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  const double E0 = mechanicalEnergy(fx.model, s);
  double drift = 0.0;
  for (int i = 0; i < static_cast<int>(std::lround(0.4 / dt)); ++i) {
    stepHumanArm(fx.model, s, {});
    drift = std::max(drift, std::abs(mechanicalEnergy(fx.model, s) - E0));
  }
  EXPECT_FALSE(s.physics_failure);
  EXPECT_GT(s.dq.norm(), 1.0);  // it really swung
  return drift;
}

TEST(HumanArm, PassiveSwingConservesEnergyAsStepShrinks) {
  // semi-implicit Euler is first order: the error must shrink with dt, i.e. the KDL terms
  // are consistent with the energy; inconsistent dynamics would leave a floor
  const double coarse = freeSwingEnergyDrift(1e-3);
  const double fine = freeSwingEnergyDrift(2.5e-4);
  EXPECT_LT(fine, 0.35 * coarse) << coarse << " J -> " << fine << " J";
  EXPECT_LT(fine, 0.2);  // [J], against ~5 J exchanged between kinetic and potential
}

TEST(HumanArm, CompliantArmStretchesUnderPullAlongShoulderHand) {
  const Fixture fx = makeFixture();
  HumanArmState s = makeHumanArmState(fx.model);
  const double psi0 = elbowAngle(s.posture);
  const Eigen::Vector3d dir = (s.posture.p_h - s.posture.p_s).normalized();
  // a 15 N stretch along shoulder->hand, the fastest way to open the elbow
  HumanArmInput in;
  in.W_f_hand = 15.0 * dir;
  run(fx.model, s, in, 1.0);
  ASSERT_FALSE(s.physics_failure);
  const double psi1 = elbowAngle(s.posture);
  EXPECT_GT(psi1 - psi0, 15 * kDeg) << "psi " << psi0 / kDeg << " -> " << psi1 / kDeg;
  // ground truth stays a rigid arm
  EXPECT_NEAR(upperArmLength(s.posture), 0.253, 1e-9);
  EXPECT_NEAR(forearmLength(s.posture), 0.264, 1e-9);
}

TEST(HumanArm, StaticArmDoesNotMove) {
  HumanArmConfig config;
  config.behaviour.mode = HumanMode::static_arm;
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  const ArmPosture p0 = s.posture;
  HumanArmInput in;
  in.W_f_hand = 20.0 * (p0.p_h - p0.p_s).normalized();
  run(fx.model, s, in, 1.0);
  EXPECT_EQ(s.q, fx.q0);
  EXPECT_EQ(elbowAngle(s.posture), elbowAngle(p0));
  EXPECT_NEAR(s.t, 1.0, 1e-9);
  EXPECT_GT(s.tau_ext.norm(), 1.0);  // it feels the pull, it just does not yield
}

TEST(HumanArm, NonCompliantArmReachesItsTargetAgainstMildPull) {
  HumanArmConfig config;
  config.behaviour.mode = HumanMode::non_compliant;
  config.behaviour.push_to_target = true;
  const Fixture probe = makeFixture();
  const ArmPosture p0 = forwardKinematics(probe.model.kinematics, probe.q0);
  // the person wants the hand 10 cm towards the body midline (+y)
  config.behaviour.W_target_p_h = p0.p_h + Eigen::Vector3d(0.0, 0.10, 0.0);
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  HumanArmInput in;
  in.W_f_hand = 3.0 * (p0.p_h - p0.p_s).normalized();  // the robot's mild stretch
  run(fx.model, s, in, 2.0);
  ASSERT_FALSE(s.physics_failure);
  const double before = (p0.p_h - config.behaviour.W_target_p_h).norm();
  const double after = (s.posture.p_h - config.behaviour.W_target_p_h).norm();
  EXPECT_LT(after, 0.6 * before) << "distance to target " << before << " -> " << after;
  EXPECT_LE(s.W_f_push.norm(), config.behaviour.max_push_force + 1e-12);

  // the same pull on the compliant arm moves the hand the other way (no push)
  const Fixture cf = makeFixture();
  HumanArmState c = makeHumanArmState(cf.model);
  run(cf.model, c, in, 2.0);
  EXPECT_GT((c.posture.p_h - config.behaviour.W_target_p_h).norm(), after + 0.03);
}

TEST(HumanArm, ConstantPushMovesHandAlongIt) {
  HumanArmConfig config;
  config.behaviour.mode = HumanMode::non_compliant;
  config.behaviour.W_push_force = {0.0, 0.0, 8.0};
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  const Eigen::Vector3d p_h0 = s.posture.p_h;
  run(fx.model, s, {}, 1.0);
  EXPECT_GT(s.posture.p_h.z() - p_h0.z(), 0.02);
}

TEST(HumanArm, FullySupportedArmSettlesAtRest) {
  HumanArmConfig config;
  config.behaviour.support_fraction = 1.0;
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model, fx.q0 + ArmAngles(0.2, -0.1, 0.3, 0.1));
  run(fx.model, s, {}, 6.0);
  EXPECT_LT((s.q - fx.q0).norm(), 2e-3);
  EXPECT_LT(s.dq.norm(), 1e-2);
}

TEST(HumanArm, PartlySupportedArmSagsToStaticEquilibrium) {
  const Fixture fx = makeFixture();  // support_fraction 0.8
  HumanArmState s = makeHumanArmState(fx.model);
  const Eigen::Vector3d p_h0 = s.posture.p_h;
  run(fx.model, s, {}, 8.0);
  ASSERT_FALSE(s.physics_failure);
  EXPECT_LT(s.dq.norm(), 1e-2);
  // at rest: K (q - q_rest) + (1 - s) G(q) = 0
  const Eigen::Vector4d G = armDynamics(fx.model, s.q, Eigen::Vector4d::Zero()).g;
  const Eigen::Vector4d residual = fx.model.behaviour.stiffness.cwiseProduct(s.q - fx.q0) +
                                   (1.0 - fx.model.behaviour.support_fraction) * G;
  EXPECT_LT(residual.norm(), 0.02);               // [N m], against ~2 N m of unsupported weight
  EXPECT_LT(s.posture.p_h.z(), p_h0.z() - 0.01);  // the unsupported weight pulls it down
}

TEST(HumanArm, JointLimitsAreInelasticStops) {
  const Fixture probe = makeFixture();
  HumanArmConfig config;
  // an elbow that cannot extend more than 0.2 rad from the start
  config.limits.q_min[2] = probe.q0[2] - 0.2;
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  HumanArmInput in;
  in.W_f_hand = 40.0 * (s.posture.p_h - s.posture.p_s).normalized();
  for (int i = 0; i < 1500; ++i) {
    stepHumanArm(fx.model, s, in);
    ASSERT_TRUE((s.q.array() >= fx.model.limits.q_min.array()).all());
    ASSERT_TRUE((s.q.array() <= fx.model.limits.q_max.array()).all());
  }
  EXPECT_FALSE(s.physics_failure);
  EXPECT_EQ(s.q[2], fx.model.limits.q_min[2]);  // pinned at the stop
  EXPECT_GE(s.dq[2], 0.0);
}

TEST(HumanArm, PointForceAtHandEqualsHandForce) {
  const Fixture fx = makeFixture();
  HumanArmState a = makeHumanArmState(fx.model);
  HumanArmState b = makeHumanArmState(fx.model);
  const Eigen::Vector3d f(3.0, -2.0, 5.0);
  HumanArmInput ia;
  ia.W_f_hand = f;
  const std::vector<PointForce> forces{{ArmSegment::forearm, a.posture.p_h, f}};
  HumanArmInput ib;
  ib.segment_forces = forces;
  stepHumanArm(fx.model, a, ia);
  stepHumanArm(fx.model, b, ib);
  EXPECT_LT((a.tau_ext - b.tau_ext).norm(), 1e-12);
  EXPECT_GT(a.tau_ext.norm(), 0.5);

  // a force on the upper arm does not load the elbow joints
  HumanArmState c = makeHumanArmState(fx.model);
  const Eigen::Vector3d mid = 0.5 * (c.posture.p_s + c.posture.p_e);
  const std::vector<PointForce> upper{{ArmSegment::upper_arm, mid, f}};
  HumanArmInput ic;
  ic.segment_forces = upper;
  stepHumanArm(fx.model, c, ic);
  EXPECT_LT(std::abs(c.tau_ext[2]) + std::abs(c.tau_ext[3]), 1e-12);
  EXPECT_GT(c.tau_ext.head<2>().norm(), 0.1);
}

TEST(HumanArm, StepDoesNotAllocate) {
  HumanArmConfig config;
  config.behaviour.mode = HumanMode::non_compliant;
  config.behaviour.push_to_target = true;
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  const std::vector<PointForce> cloth{
      {ArmSegment::upper_arm, s.posture.p_e, Eigen::Vector3d(0.0, 0.0, -1.0)},
      {ArmSegment::forearm, s.posture.p_h, Eigen::Vector3d(0.5, 0.0, 0.0)}};
  HumanArmInput in;
  in.W_f_hand = {2.0, 0.0, 1.0};
  in.segment_forces = cloth;
  stepHumanArm(fx.model, s, in);  // warm up
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i)
    stepHumanArm(fx.model, s, in);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(HumanArm, NonFiniteInputFlagsFailureWithoutCrash) {
  const Fixture fx = makeFixture();
  HumanArmState s = makeHumanArmState(fx.model);
  run(fx.model, s, {}, 0.01);
  const ArmAngles q_good = s.q;
  HumanArmInput in;
  in.W_f_hand = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  stepHumanArm(fx.model, s, in);
  EXPECT_TRUE(s.physics_failure);
  EXPECT_EQ(s.q, q_good);
  stepHumanArm(fx.model, s, {});
  EXPECT_TRUE(s.q.allFinite());
}

TEST(HumanArm, DeterministicAndCopiesAreIndependent) {
  const Fixture fx = makeFixture();
  HumanArmState a = makeHumanArmState(fx.model);
  HumanArmInput in;
  in.W_f_hand = {4.0, 1.0, 2.0};
  run(fx.model, a, in, 0.2);
  HumanArmState b = a;  // copy mid-run
  run(fx.model, a, in, 0.3);
  run(fx.model, b, in, 0.3);
  // NOLINTBEGIN(bugprone-suspicious-memory-comparison): determinism means the same bits
  EXPECT_EQ(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * 4), 0);
  EXPECT_EQ(std::memcmp(a.dq.data(), b.dq.data(), sizeof(double) * 4), 0);
  HumanArmState c = makeHumanArmState(fx.model);
  run(fx.model, c, in, 0.5);
  EXPECT_EQ(std::memcmp(a.q.data(), c.q.data(), sizeof(double) * 4), 0);
  // NOLINTEND(bugprone-suspicious-memory-comparison)
}

TEST(HumanArm, RejectsBadConfiguration) {
  const ArmPosture p = initialPosture();
  const ArmModel kin = makeArmModel(p);
  const ArmAngles q0 = inverseKinematics(kin, p);
  HumanArmConfig c;
  c.body = armPreset(ArmPreset::human1);  // lengths disagree with the mannequin posture
  EXPECT_THROW(makeHumanArmModel(kin, q0, c), std::invalid_argument);
  c = HumanArmConfig{};
  c.behaviour.support_fraction = 1.5;
  EXPECT_THROW(makeHumanArmModel(kin, q0, c), std::invalid_argument);
  c = HumanArmConfig{};
  EXPECT_THROW(makeHumanArmModel(kin, ArmAngles(0, 0, 3.0, 0), c), std::invalid_argument);
  c.dt = 0.0;
  EXPECT_THROW(makeHumanArmModel(kin, q0, c), std::invalid_argument);
  const HumanArmModel m = makeHumanArmModel(kin, q0);
  EXPECT_THROW(makeHumanArmState(m, ArmAngles(0, 2.0, 0, 0)), std::invalid_argument);
  EXPECT_EQ(humanModeFromName("static"), HumanMode::static_arm);
  EXPECT_THROW(humanModeFromName("stiff"), std::invalid_argument);
}

// ---- a person who moves (human_motion.hpp)

// The still default, and a motion that starts after the run, give the same bits: the moving
// path adds exact zeros.
TEST(HumanArm, AShoulderThatHasNotMovedYetIsBitIdentical) {
  const Fixture still = makeFixture();
  HumanArmConfig later;
  later.behaviour.shoulder_motion.W_ramp = {0.05, 0.0, 0.0};
  later.behaviour.shoulder_motion.ramp_start_s = 100.0;
  const Fixture fx = makeFixture(later);
  ASSERT_TRUE(fx.model.shoulder_moves);
  EXPECT_FALSE(still.model.shoulder_moves);
  HumanArmState a = makeHumanArmState(still.model);
  HumanArmState b = makeHumanArmState(fx.model);
  HumanArmInput in;
  in.W_f_hand = {3.0, -1.0, 2.0};
  run(still.model, a, in, 0.5);
  run(fx.model, b, in, 0.5);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.dq, b.dq);
  EXPECT_EQ(a.posture.p_h, b.posture.p_h);
}

// The shoulder follows its profile exactly; the arm keeps its lengths; the static arm keeps its
// angles and is carried rigidly.
TEST(HumanArm, TheShoulderFollowsItsProfile) {
  for (HumanMode mode : {HumanMode::compliant, HumanMode::static_arm}) {
    HumanArmConfig config;
    config.behaviour.mode = mode;
    ShoulderMotionConfig& m = config.behaviour.shoulder_motion;
    m.W_ramp = {0.06, 0.0, 0.0};
    m.ramp_start_s = 0.2;
    m.ramp_duration_s = 1.0;
    m.W_sway_amplitude = {0.0, 0.02, 0.0};
    m.sway_period_s = 0.8;
    const Fixture fx = makeFixture(config);
    HumanArmState s = makeHumanArmState(fx.model);
    const Eigen::Vector3d p_s0 = initialPosture().p_s;
    for (int i = 0; i < 1500; ++i) {
      stepHumanArm(fx.model, s, {});
      const ShoulderKinematics k = shoulderKinematics(m, s.t);
      ASSERT_NEAR((s.posture.p_s - (p_s0 + k.W_d)).norm(), 0.0, 1e-12) << s.t;
      ASSERT_NEAR((s.W_v_shoulder - k.W_v).norm(), 0.0, 1e-12);
    }
    ASSERT_FALSE(s.physics_failure);
    EXPECT_NEAR(upperArmLength(s.posture), 0.253, 1e-9);
    EXPECT_NEAR(forearmLength(s.posture), 0.264, 1e-9);
    if (mode == HumanMode::static_arm) {
      EXPECT_EQ(s.q, fx.q0);
      const ArmPosture p0 = initialPosture();
      EXPECT_NEAR((s.posture.p_h - p0.p_h - s.W_d_shoulder).norm(), 0.0, 1e-12);
      EXPECT_EQ(s.W_v_h, s.W_v_shoulder);
    }
  }
}

// The shoulder's acceleration acts on the arm as gravity would with g = a_s (the arm in the
// shoulder's translating frame feels g - a_s): the same joint torque KDL gives for that gravity.
TEST(HumanArm, BaseAccelerationActsAsGravityInTheShouldersFrame) {
  const Fixture fx = makeFixture();
  const Eigen::Vector3d a(1.5, -0.7, 2.0);
  HumanArmConfig with_a;
  with_a.W_gravity = a;
  const Fixture fa = makeFixture(with_a);
  for (const ArmAngles& q : {fx.q0, ArmAngles(0.3, -0.2, 0.9, 0.1)}) {
    const Eigen::Vector4d tau = baseAccelerationTorque(fx.model, q, a);
    const Eigen::Vector4d g_a = armDynamics(fa.model, q, Eigen::Vector4d::Zero()).g;
    EXPECT_NEAR((tau - g_a).norm(), 0.0, 1e-10 * (1.0 + g_a.norm())) << tau.transpose();
    EXPECT_GT(tau.norm(), 0.05);
  }
}

// A relaxed arm whose shoulder lunges forward lags behind (its joints turn while the shoulder
// accelerates) and, its shoulder at rest again, returns to its rest posture.
TEST(HumanArm, ALungingShoulderSwingsTheArmWhichThenSettles) {
  HumanArmConfig config;
  config.behaviour.support_fraction = 1.0;  // weightless: it rests at q_rest
  config.behaviour.shoulder_motion.W_ramp = {0.1, 0.0, 0.0};
  config.behaviour.shoulder_motion.ramp_duration_s = 0.4;
  const Fixture fx = makeFixture(config);
  HumanArmState s = makeHumanArmState(fx.model);
  double largest = 0.0;
  for (int i = 0; i < 400; ++i) {
    stepHumanArm(fx.model, s, {});
    largest = std::max(largest, (s.q - fx.q0).norm());
  }
  EXPECT_GT(largest, 0.5 * kDeg);  // it felt the lunge
  run(fx.model, s, {}, 8.0);
  ASSERT_FALSE(s.physics_failure);
  EXPECT_LT((s.q - fx.q0).norm(), 0.05 * largest);
  EXPECT_NEAR(
      (s.posture.p_s - initialPosture().p_s - config.behaviour.shoulder_motion.W_ramp).norm(), 0.0,
      1e-12);
}

// The person's own elbow torque: + flexes (psi falls), - extends; the static ablation holds q.
TEST(HumanArm, AnElbowTorqueFlexesOrExtendsTheArm) {
  const auto psiAfter = [](double torque, HumanMode mode) {
    HumanArmConfig config;
    config.behaviour.mode = mode;
    config.behaviour.elbow_torque.torque_Nm = torque;
    config.behaviour.elbow_torque.ramp_s = 0.2;
    const Fixture fx = makeFixture(config);
    HumanArmState s = makeHumanArmState(fx.model);
    run(fx.model, s, {}, 2.0);
    EXPECT_FALSE(s.physics_failure);
    return elbowAngle(s.posture);
  };
  const double psi_none = psiAfter(0.0, HumanMode::compliant);
  const double psi_flex = psiAfter(2.0, HumanMode::compliant);
  const double psi_extend = psiAfter(-2.0, HumanMode::compliant);
  EXPECT_LT(psi_flex, psi_none - 10 * kDeg) << psi_flex / kDeg << " vs " << psi_none / kDeg;
  EXPECT_GT(psi_extend, psi_none + 10 * kDeg);
  // (2 N m against the elbow's 4 N m/rad: about 0.5 rad)
  EXPECT_NEAR(psiAfter(2.0, HumanMode::static_arm), elbowAngle(initialPosture()), 1e-12);
}

TEST(HumanArm, RejectsABadMotion) {
  HumanArmConfig config;
  config.behaviour.shoulder_motion.sway_period_s = 0.0;
  EXPECT_THROW(makeFixture(config), std::invalid_argument);
  config = {};
  config.behaviour.elbow_torque.torque_Nm = std::numeric_limits<double>::infinity();
  try {
    makeFixture(config);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("behaviour.ElbowTorqueConfig: torque_Nm"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace armscye
