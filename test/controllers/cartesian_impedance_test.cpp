// Cartesian impedance controller: error conventions, torque terms against a dense oracle,
// nullspace projector properties, limits, determinism, and no heap allocation in update().
#include "controllers/cartesian_impedance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <stdexcept>

#define ARMSCYE_DEFINE_COUNTING_ALLOCATOR
#include "impedance_test_support.hpp"

namespace armscye {
namespace {

using namespace armscye::test;

// Limits off, so the output equals the sum of the terms.
CartesianImpedanceConfig unlimitedConfig() {
  CartesianImpedanceConfig c;
  c.max_torque_rate = std::numeric_limits<double>::infinity();
  c.limit_torque = false;
  return c;
}

TEST(CartesianImpedance, DefaultsAreLibfrankaExample) {
  const CartesianImpedanceConfig c;
  EXPECT_TRUE(c.stiffness.isApprox(diagonalStiffness(150, 10)));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.damping(i, i), 2.0 * std::sqrt(150.0), 1e-12);
    EXPECT_NEAR(c.damping(i + 3, i + 3), 2.0 * std::sqrt(10.0), 1e-12);
  }
  EXPECT_EQ(c.max_torque_rate * 1e-3, 1.0);  // 1 Nm per 1 ms tick
  EXPECT_NO_THROW(validate(c));
}

TEST(CartesianImpedance, ZeroErrorAndVelocityLeaveOnlyCoriolis) {
  Random r(1);
  CartesianImpedanceController ctrl(unlimitedConfig());
  for (int trial = 0; trial < 20; ++trial) {
    RobotState s = randomState(r);
    s.dq.fill(0.0);
    ctrl.setTarget(toCartesianTarget(s));
    ctrl.setNullspaceTarget(vec(s.q));
    const Torques out = ctrl.update(s, 1e-3);
    const ImpedanceTerms& t = ctrl.lastTerms();
    EXPECT_LT(t.error.norm(), 1e-12);
    EXPECT_LT(t.tau_task.norm(), 1e-10);
    EXPECT_LT(t.tau_nullspace.norm(), 1e-12);
    EXPECT_LT((vec(out.tau_J) - vec(s.coriolis)).norm(), 1e-10);
  }
  // Away from the nullspace target the task torque is still zero.
  RobotState s = randomState(r);
  s.dq.fill(0.0);
  ctrl.setTarget(toCartesianTarget(s));
  ctrl.setNullspaceTarget(pandaReadyPosture());
  ctrl.update(s, 1e-3);
  EXPECT_LT(ctrl.lastTerms().tau_task.norm(), 1e-10);
  EXPECT_GT(ctrl.lastTerms().tau_nullspace.norm(), 1e-3);
}

TEST(CartesianImpedance, GravityIsNeverCommanded) {
  Random r(2);
  RobotState s = randomState(r);
  RobotState s2 = s;
  for (double& g : s2.gravity) {
    g += 50.0;
  }
  const CartesianImpedanceConfig c = unlimitedConfig();
  const CartesianTarget target{{0.3, 0.1, 0.5}, Eigen::Quaterniond::Identity()};
  const ImpedanceTerms a = computeImpedance(c, target, s, 1e-3);
  const ImpedanceTerms b = computeImpedance(c, target, s2, 1e-3);
  EXPECT_EQ(a.tau_command, b.tau_command);
}

TEST(CartesianImpedance, PositionErrorIsCurrentMinusDesired) {
  const CartesianTarget target{{0.4, -0.1, 0.3}, Eigen::Quaterniond::Identity()};
  const Vector6d e =
      poseError(Eigen::Vector3d(0.45, -0.1, 0.28), Eigen::Quaterniond::Identity(), target);
  EXPECT_NEAR(e(0), 0.05, 1e-15);
  EXPECT_NEAR(e(1), 0.0, 1e-15);
  EXPECT_NEAR(e(2), -0.02, 1e-15);
  EXPECT_LT(e.tail<3>().norm(), 1e-15);
}

TEST(CartesianImpedance, OrientationErrorTenDegreesAboutZ) {
  // End effector turned +10 deg about z from the target: libfranka's error is the error
  // quaternion's vector part, +sin(5 deg) along z; 2 asin|e| recovers the 10 deg.
  const double angle = 10.0 * kPi / 180.0;
  const Eigen::Quaterniond current(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  const CartesianTarget target{Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()};
  const Vector6d e = poseError(Eigen::Vector3d::Zero(), current, target);
  EXPECT_NEAR(e(3), 0.0, 1e-15);
  EXPECT_NEAR(e(4), 0.0, 1e-15);
  EXPECT_NEAR(e(5), std::sin(angle / 2), 1e-15);
  EXPECT_NEAR(2.0 * std::asin(e.tail<3>().norm()), angle, 1e-14);
  // The restoring torque -K e turns it back (negative about z).
  EXPECT_LT(-(CartesianImpedanceConfig{}.stiffness * e)(5), 0.0);
  // Opposite quaternion sign of the current orientation: same error (hemisphere flip).
  Eigen::Quaterniond flipped = current;
  flipped.coeffs() = -flipped.coeffs();
  EXPECT_TRUE(poseError(Eigen::Vector3d::Zero(), flipped, target).isApprox(e, 1e-15));
}

TEST(CartesianImpedance, OrientationErrorMatchesAxisAngleOracle) {
  Random r(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Quaterniond q_d = r.rotation();
    const Eigen::Vector3d axis = r.unit();
    const double angle = r.uniform(-3.0, 3.0);
    // Current = rotation by angle about a base-frame axis, applied to the target.
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)) * q_d;
    Eigen::Quaterniond q_d_any = q_d;
    if (trial % 2 == 1) {
      q_d_any.coeffs() = -q_d_any.coeffs();  // either sign of the target works
    }
    const Vector6d e = poseError(Eigen::Vector3d::Zero(), q, {Eigen::Vector3d::Zero(), q_d_any});
    EXPECT_LT((e.tail<3>() - std::sin(angle / 2) * axis).norm(), 1e-12) << "trial " << trial;
  }
}

TEST(CartesianImpedance, TermsMatchDenseOracle) {
  Random r(4);
  for (const NullspaceProjector projector :
       {NullspaceProjector::dynamically_consistent, NullspaceProjector::pseudo_inverse}) {
    for (int trial = 0; trial < 50; ++trial) {
      CartesianImpedanceConfig c = unlimitedConfig();
      c.projector = projector;
      // A full symmetric PSD stiffness with a separate damping.
      const Matrix6d B = r.matrix<6, 6>();
      c.stiffness = 50.0 * B * B.transpose();
      c.damping = criticalDamping(c.stiffness) + Matrix6d::Identity();
      c.nullspace_stiffness = r.uniform(0.1, 5.0);
      c.q_d_nullspace = r.matrix<7, 1>();
      const RobotState s = randomState(r);
      const CartesianTarget target{r.vector3(0.6), r.rotation()};

      const Jacobian6x7 J = jacobianOf(s);
      const Matrix7d M = massOf(s);
      const Vector7d q = vec(s.q), dq = vec(s.dq);
      const Vector6d e = poseError(s, target);
      const Vector7d tau_task = J.transpose() * (-c.stiffness * e - c.damping * J * dq);
      const double l2 = c.singular_damping * c.singular_damping;
      Eigen::Matrix<double, 6, 7> J_T_pinv;
      if (projector == NullspaceProjector::dynamically_consistent) {
        const Matrix7d M_inv = M.inverse();
        J_T_pinv = (J * M_inv * J.transpose() + l2 * Matrix6d::Identity()).inverse() * J * M_inv;
      } else {
        J_T_pinv = (J * J.transpose() + l2 * Matrix6d::Identity()).inverse() * J;
      }
      const Vector7d z = c.nullspace_stiffness * (c.q_d_nullspace - q) -
                         2.0 * std::sqrt(c.nullspace_stiffness) * dq;
      const Vector7d tau_ns = (Matrix7d::Identity() - J.transpose() * J_T_pinv) * z;
      const Vector7d expected = tau_task + tau_ns + vec(s.coriolis);

      const ImpedanceTerms t = computeImpedance(c, target, s, 1e-3);
      EXPECT_EQ(t.projector_used, projector);
      EXPECT_LT((t.tau_task - tau_task).norm(), 1e-9 * (1.0 + tau_task.norm()));
      EXPECT_LT((t.tau_nullspace - tau_ns).norm(), 1e-9 * (1.0 + tau_ns.norm()));
      EXPECT_LT((t.tau_command - expected).norm(), 1e-9 * (1.0 + expected.norm()));
    }
  }
}

TEST(CartesianImpedance, StiffnessForceIsMinusKeAndDampingMinusDv) {
  Random r(5);
  CartesianImpedanceConfig c = unlimitedConfig();
  c.nullspace_stiffness = 0.0;
  RobotState s = randomState(r);
  s.dq.fill(0.0);
  CartesianTarget target = toCartesianTarget(s);
  target.position -= Eigen::Vector3d(0.01, -0.02, 0.03);  // e_pos = (0.01, -0.02, 0.03)
  ImpedanceTerms t = computeImpedance(c, target, s, 1e-3);
  EXPECT_TRUE(t.wrench.head<3>().isApprox(-150.0 * Eigen::Vector3d(0.01, -0.02, 0.03), 1e-12));
  EXPECT_LT(t.wrench.tail<3>().norm(), 1e-12);
  EXPECT_TRUE(t.tau_task.isApprox(jacobianOf(s).transpose() * t.wrench, 1e-12));

  s = randomState(r);
  const Vector6d v = jacobianOf(s) * vec(s.dq);
  t = computeImpedance(c, toCartesianTarget(s), s, 1e-3);
  EXPECT_TRUE(t.wrench.isApprox(-c.damping * v, 1e-12));
}

// J M^-1 tau_ns = 0 (dynamically consistent) or J tau_ns = 0 (pseudo-inverse), relative to the
// size of the torque before projection.
double nullspaceLeak(NullspaceProjector projector, double singular_damping, Random& r) {
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    CartesianImpedanceConfig c = unlimitedConfig();
    c.projector = projector;
    c.singular_damping = singular_damping;
    c.nullspace_stiffness = 2.0;
    c.stiffness.setZero();
    c.damping.setZero();
    const RobotState s = randomState(r);
    const ImpedanceTerms t = computeImpedance(c, toCartesianTarget(s), s, 1e-3);
    const Jacobian6x7 J = jacobianOf(s);
    const Vector7d z = 2.0 * (c.q_d_nullspace - vec(s.q)) - 2.0 * std::sqrt(2.0) * vec(s.dq);
    EXPECT_GT(t.tau_nullspace.norm(), 1e-6 * z.norm());  // not trivially zero
    const Vector6d leak = projector == NullspaceProjector::dynamically_consistent
                              ? Vector6d(J * massOf(s).llt().solve(t.tau_nullspace))
                              : Vector6d(J * t.tau_nullspace);
    const double scale = projector == NullspaceProjector::dynamically_consistent
                             ? (J * massOf(s).llt().solve(z)).norm()
                             : (J * z).norm();
    worst = std::max(worst, leak.norm() / scale);
  }
  return worst;
}

TEST(CartesianImpedance, DynamicallyConsistentNullspaceCausesNoEndEffectorAcceleration) {
  Random r(6);
  EXPECT_LT(nullspaceLeak(NullspaceProjector::dynamically_consistent, 0.0, r), 1e-10);
  EXPECT_LT(nullspaceLeak(NullspaceProjector::dynamically_consistent, 1e-3, r), 1e-4);
}

TEST(CartesianImpedance, PseudoInverseNullspaceCausesNoEndEffectorWrench) {
  Random r(7);
  EXPECT_LT(nullspaceLeak(NullspaceProjector::pseudo_inverse, 0.0, r), 1e-10);
  EXPECT_LT(nullspaceLeak(NullspaceProjector::pseudo_inverse, 1e-3, r), 1e-4);
}

TEST(CartesianImpedance, SingularMassFallsBackToPseudoInverse) {
  Random r(8);
  RobotState s = randomState(r);
  s.mass.fill(0.0);  // a simulator that does not fill the mass matrix
  const ImpedanceTerms t = computeImpedance(unlimitedConfig(), {}, s, 1e-3);
  EXPECT_EQ(t.projector_used, NullspaceProjector::pseudo_inverse);
  EXPECT_TRUE(t.finite);
  EXPECT_TRUE(t.tau_command.allFinite());
  EXPECT_LT((jacobianOf(s) * t.tau_nullspace).norm(), 1e-4 * t.tau_nullspace.norm());
}

TEST(CartesianImpedance, SingularJacobianStaysFinite) {
  Random r(9);
  RobotState s = randomState(r);
  s.zero_jacobian.fill(0.0);
  for (const NullspaceProjector p :
       {NullspaceProjector::dynamically_consistent, NullspaceProjector::pseudo_inverse}) {
    CartesianImpedanceConfig c = unlimitedConfig();
    c.projector = p;
    const ImpedanceTerms t = computeImpedance(c, {}, s, 1e-3);
    EXPECT_TRUE(t.finite);
    EXPECT_TRUE(t.tau_command.allFinite());
  }
}

TEST(CartesianImpedance, TorqueRateLimitRespectedOverRandomJumps) {
  Random r(10);
  CartesianImpedanceConfig c;
  c.stiffness = diagonalStiffness(3000, 300);  // large torques, so the limit is active
  c.damping = criticalDamping(c.stiffness);
  CartesianImpedanceController ctrl(c);
  int saturated = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    RobotState s = randomState(r);
    for (double& tau : s.tau_J_d) {
      tau = r.uniform(-10, 10);
    }
    const double dts[] = {1e-3, 1e-3, 5e-4, 2e-3, 0.0};
    const double dt = dts[trial % 5];
    ctrl.setTarget(r.vector3(1.0), r.rotation());
    const Vector7d tau = vec(ctrl.update(s, dt).tau_J);
    const Vector7d step = (tau - vec(s.tau_J_d)).cwiseAbs();
    EXPECT_LE(step.maxCoeff(), 1000.0 * dt * (1.0 + 1e-12) + 1e-12) << "trial " << trial;
    if ((ctrl.lastTerms().tau_unsaturated - vec(s.tau_J_d)).cwiseAbs().maxCoeff() >
        1000.0 * dt + 1e-9) {
      ++saturated;
    }
  }
  EXPECT_GT(saturated, 1000);  // the limit was actually exercised
}

TEST(CartesianImpedance, RateLimitedCommandConvergesAfterAJump) {
  // Closed loop on the command: tau_J_d is the previous output; the command ramps at 1 Nm per
  // tick towards the unsaturated torque and then tracks it exactly.
  Random r(11);
  CartesianImpedanceConfig c;
  c.limit_torque = false;
  CartesianImpedanceController ctrl(c);
  RobotState s = randomState(r);
  s.tau_J_d.fill(0.0);
  ctrl.setTarget(toCartesianTarget(s).position + Eigen::Vector3d(0.1, 0, 0), r.rotation());
  Vector7d previous = Vector7d::Zero();
  for (int tick = 0; tick < 200; ++tick) {
    const Torques out = ctrl.update(s, 1e-3);
    const Vector7d tau = vec(out.tau_J);
    EXPECT_LE((tau - previous).cwiseAbs().maxCoeff(), 1.0 + 1e-12);
    previous = tau;
    s.tau_J_d = out.tau_J;
  }
  EXPECT_LT((previous - ctrl.lastTerms().tau_unsaturated).norm(), 1e-12);
}

TEST(CartesianImpedance, TorqueLimitsClamp) {
  Random r(12);
  CartesianImpedanceConfig c;
  c.stiffness = diagonalStiffness(1e5, 1e4);
  c.damping = criticalDamping(c.stiffness);
  c.max_torque_rate = std::numeric_limits<double>::infinity();
  const RobotState s = randomState(r);
  const ImpedanceTerms t = computeImpedance(c, {{2.0, 2.0, 2.0}, r.rotation()}, s, 1e-3);
  EXPECT_GT((t.tau_unsaturated.cwiseAbs() - c.torque_limits).maxCoeff(), 0.0);
  EXPECT_LE((t.tau_command.cwiseAbs() - c.torque_limits).maxCoeff(), 0.0);
}

TEST(CartesianImpedance, NonFiniteStateHoldsLastCommand) {
  Random r(13);
  RobotState s = randomState(r);
  s.dq[3] = std::numeric_limits<double>::quiet_NaN();
  CartesianImpedanceController ctrl;
  const Torques out = ctrl.update(s, 1e-3);
  EXPECT_FALSE(ctrl.lastTerms().finite);
  EXPECT_EQ(vec(out.tau_J), vec(s.tau_J_d));
}

TEST(CartesianImpedance, Deterministic) {
  Random r1(14), r2(14);
  CartesianImpedanceController a, b;
  for (int tick = 0; tick < 200; ++tick) {
    const RobotState s1 = randomState(r1), s2 = randomState(r2);
    const Eigen::Vector3d x = r1.vector3(0.5);
    const Eigen::Quaterniond q = r1.rotation();
    r2.vector3(0.5);
    r2.rotation();
    a.setTarget(x, q);
    b.setTarget(x, q);
    const Torques ta = a.update(s1, 1e-3);
    const Torques tb = b.update(s2, 1e-3);
    const Torques ta2 = a.update(s1, 1e-3);  // same inputs again: same output
    // NOLINTBEGIN(bugprone-suspicious-memory-comparison): determinism means the same bits
    EXPECT_EQ(std::memcmp(ta.tau_J.data(), tb.tau_J.data(), sizeof(ta.tau_J)), 0);
    EXPECT_EQ(std::memcmp(ta.tau_J.data(), ta2.tau_J.data(), sizeof(ta.tau_J)), 0);
    // NOLINTEND(bugprone-suspicious-memory-comparison)
  }
}

void* volatile g_escape = nullptr;  // keeps the compiler from eliding the test allocations

TEST(CartesianImpedance, AllocationCounterWorks) {
#if !ARMSCYE_COUNT_MALLOC
  GTEST_SKIP() << "sanitizer build: its allocator replaces the counting one";
#endif
  volatile int n = 16;
  long before = g_allocations.load();
  {
    const std::unique_ptr<double[]> p(new double[n]);
    p[0] = 1.0;
    g_escape = p.get();
  }
  EXPECT_GT(g_allocations.load() - before, 0);
  before = g_allocations.load();
  {
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    v.setZero();
    g_escape = v.data();
  }
  EXPECT_GT(g_allocations.load() - before, 0);  // Eigen's heap storage is seen too
}

TEST(CartesianImpedance, UpdateDoesNotAllocate) {
  Random r(15);
  RobotState states[8];
  for (RobotState& s : states) {
    s = randomState(r);
  }
  RobotState no_mass = states[0];
  no_mass.mass.fill(0.0);
  CartesianImpedanceConfig pinv;
  pinv.projector = NullspaceProjector::pseudo_inverse;
  CartesianImpedanceController a, b(pinv);
  const Matrix6d K = diagonalStiffness(300, 20);
  const Matrix6d D = criticalDamping(K);
  double sink = 0.0;
  const long before = g_allocations.load();
  for (int tick = 0; tick < 1000; ++tick) {
    a.setTarget(Eigen::Vector3d(0.4, 0.0, 0.3), Eigen::Quaterniond::Identity());
    a.setStiffness(K, D);
    sink += a.update(states[tick % 8], 1e-3).tau_J[0];
    sink += b.update(states[tick % 8], 1e-3).tau_J[1];
    sink += a.update(no_mass, 1e-3).tau_J[2];
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(CartesianImpedance, CriticalDampingIsMatrixSquareRoot) {
  const Matrix6d K_diag = diagonalStiffness(150, 10);
  const Matrix6d D_diag = criticalDamping(K_diag);
  EXPECT_EQ(D_diag(0, 0), 2.0 * std::sqrt(150.0));
  EXPECT_EQ(D_diag(5, 5), 2.0 * std::sqrt(10.0));
  EXPECT_EQ((D_diag - Matrix6d(D_diag.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);

  // Rank one: k d d^T -> 2 sqrt(k) d d^T.
  Vector6d d = Vector6d::Zero();
  d.head<3>() = Eigen::Vector3d(1, 2, -2) / 3.0;
  const Matrix6d D1 = criticalDamping(200.0 * d * d.transpose());
  EXPECT_LT((D1 - 2.0 * std::sqrt(200.0) * d * d.transpose()).norm(), 1e-10);

  // General SPD: (D/2)^2 = K.
  Random r(16);
  const Matrix6d B = r.matrix<6, 6>();
  const Matrix6d K = B * B.transpose();
  const Matrix6d D = criticalDamping(K);
  EXPECT_LT((0.25 * D * D - K).norm(), 1e-10 * K.norm());
}

TEST(CartesianImpedance, ValidationRejectsBadConfig) {
  CartesianImpedanceConfig c;
  c.stiffness(0, 1) = 5.0;  // asymmetric
  EXPECT_THROW(CartesianImpedanceController{c}, std::invalid_argument);
  c = {};
  c.damping(2, 2) = -1.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.stiffness(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.torque_limits(6) = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.max_torque_rate = -1.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.nullspace_stiffness = -0.1;
  try {
    validate(c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nullspace_stiffness"), std::string::npos);
  }
}

TEST(CartesianImpedance, ColumnMajorLayout) {
  // O_T_EE translation sits in elements 12..14; the target is read back from there.
  RobotState s;
  packPose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0.2, 0.3), s);
  EXPECT_EQ(s.O_T_EE[12], 0.1);
  const CartesianTarget t = toCartesianTarget(s);
  EXPECT_EQ(t.position, Eigen::Vector3d(0.1, 0.2, 0.3));
  // One Jacobian entry J(1, 4): a y error of 1 mm acts on joint 5 only.
  s.zero_jacobian.fill(0.0);
  s.zero_jacobian[4 * 6 + 1] = 0.5;
  CartesianImpedanceConfig c = unlimitedConfig();
  c.nullspace_stiffness = 0.0;
  const ImpedanceTerms terms =
      computeImpedance(c, {{0.1, 0.199, 0.3}, Eigen::Quaterniond::Identity()}, s, 1e-3);
  Vector7d expected = Vector7d::Zero();
  expected(4) = 0.5 * -150.0 * 0.001;
  EXPECT_LT((terms.tau_task - expected).norm(), 1e-12);
}

}  // namespace
}  // namespace armscye
