// Optimal stretch controller: eq. (2) stiffness k_x d d^T, no stiffness force across
// p_s->p_h, -k_x e along it, light damping across, target on the ray, degenerate postures,
// rate limit through the composition, determinism, no heap allocation.
#include "controllers/optimal_stretch.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#define ARMSCYE_DEFINE_COUNTING_ALLOCATOR
#include "impedance_test_support.hpp"

namespace armscye {
namespace {

using namespace armscye::test;

// A unit vector normal to d.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& d, Random& r) {
  const Eigen::Vector3d v = r.unit();
  return (v - v.dot(d) * d).normalized();
}

// Limits and nullspace off, so the wrench is the stiffness/damping force alone.
OptimalStretchConfig plainConfig() {
  OptimalStretchConfig c;
  c.impedance.max_torque_rate = std::numeric_limits<double>::infinity();
  c.impedance.limit_torque = false;
  c.impedance.nullspace_stiffness = 0.0;
  return c;
}

// A state whose end effector sits at `x` with orientation `q`, at rest.
RobotState stateAt(const Eigen::Vector3d& x, const Eigen::Quaterniond& q, Random& r) {
  RobotState s = randomState(r);
  packPose(q.toRotationMatrix(), x, s);
  s.dq.fill(0.0);
  return s;
}

TEST(OptimalStretch, GammaMapsXAxisOntoDirection) {
  Random r(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d d = trial == 0 ? Eigen::Vector3d(-1, 0, 0) : r.unit();
    const Eigen::Matrix3d G = stretchRotation(d);
    EXPECT_LT((G * Eigen::Vector3d::UnitX() - d).norm(), 1e-15);
    EXPECT_LT((G.transpose() * G - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(G.determinant(), 1.0, 1e-14);
    // Eq. (2) with our Gamma: Gamma diag(k_x, 0, 0) Gamma^T = k_x d d^T; the paper's form
    // Gamma'^T K Gamma' with its global-to-local Gamma' = Gamma^T is the same matrix.
    const Eigen::Matrix3d K_local = Eigen::Vector3d(250.0, 0.0, 0.0).asDiagonal();
    const Eigen::Matrix3d K = G * K_local * G.transpose();
    const Eigen::Matrix3d G_prime = G.transpose();
    EXPECT_LT((K - stretchStiffness(d, 250.0)).norm(), 1e-12);
    EXPECT_LT((G_prime.transpose() * K_local * G_prime - 250.0 * d * d.transpose()).norm(), 1e-12);
  }
}

TEST(OptimalStretch, GainsAreDirectional) {
  Random r(2);
  const OptimalStretchConfig c = plainConfig();
  const Eigen::Vector3d d = r.unit();
  const StretchGains g = stretchGains(c, d);
  const Eigen::Vector3d n = perpendicular(d, r);
  const Eigen::Matrix3d K_t = g.stiffness.topLeftCorner<3, 3>();
  const Eigen::Matrix3d D_t = g.damping.topLeftCorner<3, 3>();
  EXPECT_LT((K_t * n).norm(), 1e-12);
  EXPECT_LT((K_t * d - c.k_x * d).norm(), 1e-12);
  EXPECT_LT((D_t * d - 2.0 * std::sqrt(c.k_x) * d).norm(), 1e-12);   // critical along d
  EXPECT_LT((D_t * n - c.damping_perpendicular * n).norm(), 1e-12);  // light across
  const Eigen::Matrix3d K_r = g.stiffness.bottomRightCorner<3, 3>();
  EXPECT_TRUE(K_r.isApprox(c.rotational_stiffness * Eigen::Matrix3d::Identity()));
  const Eigen::Matrix3d K_rt = g.stiffness.topRightCorner<3, 3>();
  EXPECT_EQ(K_rt.norm(), 0.0);
  CartesianImpedanceConfig ic;
  ic.stiffness = g.stiffness;
  ic.damping = g.damping;
  EXPECT_NO_THROW(validate(ic));  // symmetric PSD
}

TEST(OptimalStretch, PerpendicularDisplacementMeetsNoStiffness) {
  Random r(3);
  const OptimalStretchConfig c = plainConfig();
  for (int trial = 0; trial < 100; ++trial) {
    OptimalStretchController ctrl(c);
    const Eigen::Vector3d p_s = r.vector3(0.5);
    const Eigen::Vector3d p_h = p_s + r.uniform(0.2, 0.5) * r.unit();
    const Eigen::Vector3d d = (p_h - p_s).normalized();
    ctrl.setPosture(p_s, p_h);
    const Eigen::Vector3d x_d = stretchTarget(c, p_s, p_h, d);
    const Eigen::Quaterniond q = r.rotation();
    ctrl.setOrientationTarget(q);

    // Displaced across d from the target: no stiffness force, no task torque.
    const Eigen::Vector3d across = r.uniform(-0.2, 0.2) * perpendicular(d, r);
    RobotState s = stateAt(x_d + across, q, r);
    ctrl.update(s, 1e-3);
    const ImpedanceTerms& t = ctrl.lastTerms();
    EXPECT_LT((t.error.head<3>() - across).norm(), 1e-12);
    EXPECT_LT(t.wrench.norm(), 1e-10) << "trial " << trial;
    EXPECT_LT(t.tau_task.norm(), 1e-10);

    // Displaced along d: -k_x e along d (plus nothing across).
    const double along = r.uniform(-0.1, 0.1);
    s = stateAt(x_d + along * d + across, q, r);
    ctrl.update(s, 1e-3);
    const ImpedanceTerms& t2 = ctrl.lastTerms();
    EXPECT_LT((t2.wrench.head<3>() - (-c.k_x * along) * d).norm(), 1e-10);
    EXPECT_LT(t2.wrench.tail<3>().norm(), 1e-10);
    EXPECT_LT((t2.tau_task - jacobianOf(s).transpose() * t2.wrench).norm(), 1e-10);
  }
}

TEST(OptimalStretch, PullsAlongShoulderToHandFromTheHand) {
  Random r(4);
  const OptimalStretchConfig c = plainConfig();
  OptimalStretchController ctrl(c);
  const Eigen::Vector3d p_s(0.5, 0.3, 0.4);
  const Eigen::Vector3d p_h(0.6, 0.0, 0.35);
  const Eigen::Vector3d d = (p_h - p_s).normalized();
  ctrl.setPosture(p_s, p_h);
  const RobotState s = stateAt(p_h, Eigen::Quaterniond::Identity(), r);  // EE at the hand
  ctrl.update(s, 1e-3);
  EXPECT_LT((ctrl.direction() - d).norm(), 1e-15);
  EXPECT_LT((ctrl.target().position - (p_h + c.stretch_distance * d)).norm(), 1e-15);
  EXPECT_LT((ctrl.lastTerms().wrench.head<3>() - c.k_x * c.stretch_distance * d).norm(), 1e-10);
}

TEST(OptimalStretch, ReachCapStopsThePullOnTheStraightArm) {
  OptimalStretchConfig c = plainConfig();
  c.max_reach = 0.517;  // l_upper + l_fore of the mannequin
  const Eigen::Vector3d p_s(0, 0, 0);
  const Eigen::Vector3d d = Eigen::Vector3d(1, 1, 0).normalized();
  // Bent arm: the target is stretch_distance beyond the hand.
  EXPECT_LT((stretchTarget(c, p_s, 0.40 * d, d) - 0.45 * d).norm(), 1e-15);
  // Nearly straight: capped at max_reach.
  EXPECT_LT((stretchTarget(c, p_s, 0.50 * d, d) - 0.517 * d).norm(), 1e-15);
  EXPECT_LT((stretchTarget(c, p_s, 0.517 * d, d) - 0.517 * d).norm(), 1e-15);
}

TEST(OptimalStretch, LightDampingAcrossCriticalAlong) {
  Random r(5);
  const OptimalStretchConfig c = plainConfig();
  OptimalStretchController ctrl(c);
  const Eigen::Vector3d p_s(0.4, 0.2, 0.5), p_h(0.7, 0.1, 0.45);
  const Eigen::Vector3d d = (p_h - p_s).normalized();
  ctrl.setPosture(p_s, p_h);
  ctrl.setOrientationTarget(Eigen::Quaterniond::Identity());
  RobotState s = stateAt(stretchTarget(c, p_s, p_h, d), Eigen::Quaterniond::Identity(), r);
  // Joint velocity producing an end-effector twist v (least squares through J).
  const Jacobian6x7 J = jacobianOf(s);
  const Eigen::Vector3d n = perpendicular(d, r);
  Vector6d v = Vector6d::Zero();
  v.head<3>() = 0.1 * n + 0.05 * d;
  const Vector7d dq = J.completeOrthogonalDecomposition().solve(v);
  for (int i = 0; i < 7; ++i) {
    s.dq[i] = dq(i);
  }
  ctrl.update(s, 1e-3);
  const Eigen::Vector3d f = ctrl.lastTerms().wrench.head<3>();
  EXPECT_NEAR(f.dot(n), -c.damping_perpendicular * 0.1, 1e-9);
  EXPECT_NEAR(f.dot(d), -2.0 * std::sqrt(c.k_x) * 0.05, 1e-9);
}

TEST(OptimalStretch, HoldsOrientationLatchedAtFirstUpdate) {
  Random r(6);
  const OptimalStretchConfig c = plainConfig();
  OptimalStretchController ctrl(c);
  ctrl.setPosture(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.4, 0, 0));
  const Eigen::Quaterniond q0 = r.rotation();
  RobotState s = stateAt(Eigen::Vector3d(0.4, 0, 0), q0, r);
  ctrl.update(s, 1e-3);
  EXPECT_LT(ctrl.lastTerms().error.tail<3>().norm(), 1e-12);
  // Turn the hand 10 deg about z: a restoring moment -k_rot sin(5 deg) about z.
  const double angle = 10.0 * kPi / 180.0;
  const Eigen::Quaterniond q1 =
      Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())) * q0;
  s = stateAt(Eigen::Vector3d(0.4, 0, 0), q1, r);
  ctrl.update(s, 1e-3);
  const Eigen::Vector3d m = ctrl.lastTerms().wrench.tail<3>();
  EXPECT_LT((m - Eigen::Vector3d(0, 0, -c.rotational_stiffness * std::sin(angle / 2))).norm(),
            1e-12);
}

TEST(OptimalStretch, DegeneratePostureKeepsLastDirection) {
  Random r(7);
  const OptimalStretchConfig c = plainConfig();
  OptimalStretchController ctrl(c);
  EXPECT_FALSE(ctrl.hasDirection());
  EXPECT_EQ(ctrl.direction(), Eigen::Vector3d::UnitX());  // initial_direction

  // Before any posture: hold position, no pull.
  RobotState s = stateAt(Eigen::Vector3d(0.3, 0.1, 0.2), Eigen::Quaterniond::Identity(), r);
  ctrl.update(s, 1e-3);
  EXPECT_LT(ctrl.lastTerms().wrench.head<3>().norm(), 1e-12);

  // Hand on the shoulder, from the start: initial direction, finite torques.
  ctrl.setPosture(Eigen::Vector3d(0.3, 0.1, 0.2), Eigen::Vector3d(0.3, 0.1, 0.2));
  EXPECT_FALSE(ctrl.hasDirection());
  EXPECT_TRUE(ctrl.update(s, 1e-3).tau_J[0] == ctrl.lastTerms().tau_command(0));
  EXPECT_TRUE(ctrl.lastTerms().finite);
  EXPECT_TRUE(ctrl.lastTerms().tau_command.allFinite());

  // A valid posture, then a collapsed one and a NaN one: the direction stays.
  const Eigen::Vector3d p_s(0, 0, 0), p_h(0.1, 0.3, -0.2);
  const Eigen::Vector3d d = p_h.normalized();
  ctrl.setPosture(p_s, p_h);
  EXPECT_TRUE(ctrl.hasDirection());
  ctrl.setPosture(p_s, p_s + Eigen::Vector3d(1e-9, 0, 0));
  EXPECT_LT((ctrl.direction() - d).norm(), 1e-15);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ctrl.setPosture(p_s, Eigen::Vector3d(nan, 0, 0));
  EXPECT_LT((ctrl.direction() - d).norm(), 1e-15);
  ctrl.update(s, 1e-3);
  EXPECT_TRUE(ctrl.lastTerms().finite);
  EXPECT_TRUE(ctrl.lastTerms().tau_command.allFinite());
  EXPECT_TRUE(ctrl.target().position.allFinite());
}

TEST(OptimalStretch, TorqueRateLimitRespected) {
  Random r(8);
  OptimalStretchConfig c;  // default limits
  c.k_x = 2000.0;
  OptimalStretchController ctrl(c);
  for (int trial = 0; trial < 1000; ++trial) {
    RobotState s = randomState(r);
    ctrl.setPosture(r.vector3(1.0), r.vector3(1.0));
    const Vector7d tau = vec(ctrl.update(s, 1e-3).tau_J);
    EXPECT_LE((tau - vec(s.tau_J_d)).cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  }
}

TEST(OptimalStretch, Deterministic) {
  Random r1(9), r2(9);
  OptimalStretchController a, b;
  for (int tick = 0; tick < 200; ++tick) {
    const RobotState s1 = randomState(r1), s2 = randomState(r2);
    const Eigen::Vector3d ps1 = r1.vector3(0.5), ph1 = r1.vector3(0.5);
    const Eigen::Vector3d ps2 = r2.vector3(0.5), ph2 = r2.vector3(0.5);
    a.setPosture(ps1, ph1);
    b.setPosture(ps2, ph2);
    const Torques ta = a.update(s1, 1e-3);
    const Torques tb = b.update(s2, 1e-3);
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): determinism means the same bits
    EXPECT_EQ(std::memcmp(ta.tau_J.data(), tb.tau_J.data(), sizeof(ta.tau_J)), 0);
  }
}

TEST(OptimalStretch, UpdateDoesNotAllocate) {
  Random r(10);
  RobotState states[8];
  Eigen::Vector3d hands[8];
  for (int i = 0; i < 8; ++i) {
    states[i] = randomState(r);
    hands[i] = r.vector3(0.5);
  }
  OptimalStretchController ctrl;
  double sink = 0.0;
  const long before = g_allocations.load();
  for (int tick = 0; tick < 1000; ++tick) {
    ctrl.setPosture(Eigen::Vector3d::Zero(), hands[tick % 8]);
    sink += ctrl.update(states[tick % 8], 1e-3).tau_J[tick % 7];
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(OptimalStretch, ValidationRejectsBadConfig) {
  OptimalStretchConfig c;
  c.k_x = -1.0;
  EXPECT_THROW(OptimalStretchController{c}, std::invalid_argument);
  c = {};
  c.min_arm_span = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.initial_direction.setZero();
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.impedance.max_torque_rate = -1.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
