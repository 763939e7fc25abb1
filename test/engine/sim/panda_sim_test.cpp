// PandaSim: gravity compensation, holding a pose (joint PD and the Cartesian impedance
// controller), external wrenches, torque/torque-rate/position limits, failure flags,
// determinism, energy and allocation-free ticks.
#include "engine/sim/panda_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <random>
#include <string>

#include "controllers/cartesian_impedance.hpp"

// Allocation counter for the real-time test: counts every global operator new while armed.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
// free() through an opaque pointer: GCC would otherwise flag free() of a pointer that came from
// operator new as a mismatch; the malloc/free pairing is correct by construction.
namespace {
void (*volatile g_free)(void*) = std::free;
}  // namespace
void operator delete(void* p) noexcept {
  g_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  g_free(p);
}
#include "test/nothrow_new.hpp"

namespace armscye {
namespace {

std::shared_ptr<const PandaModel> model() {
  static const auto m = std::make_shared<const PandaModel>();
  return m;
}

Torques zeroTorques() {
  return Torques{};
}

Torques toTorques(const Vector7d& tau) {
  Torques t;
  Eigen::Map<Vector7d>(t.tau_J.data()) = tau;
  return t;
}

// franka's joint_impedance example gains.
Torques jointPd(const PandaSim& sim, const Vector7d& q_d) {
  const Vector7d kp = (Vector7d() << 600, 600, 600, 600, 250, 150, 50).finished();
  const Vector7d kd = (Vector7d() << 50, 50, 50, 50, 30, 25, 15).finished();
  return toTorques(kp.cwiseProduct(q_d - sim.q()) - kd.cwiseProduct(sim.dq()));
}

TEST(PandaSim, ZeroCommandHoldsStillUnderGravity) {
  PandaSim sim(model());
  const Vector7d q0 = sim.q();
  const Eigen::Vector3d p0 = sim.tcpPoseW().translation();
  for (int k = 0; k < 2000; ++k) {
    sim.step(zeroTorques());
  }
  EXPECT_FALSE(sim.failed());
  EXPECT_LT((sim.q() - q0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((sim.tcpPoseW().translation() - p0).norm(), 1e-12);
  EXPECT_NEAR(sim.time(), 2.0, 1e-9);
  // The firmware's compensation is what holds it: the motors carry G(q).
  const Eigen::Map<const Vector7d> G(sim.readState().gravity.data());
  EXPECT_TRUE(sim.motorTorque().isApprox(G, 1e-12));
}

TEST(PandaSim, WithoutGravityCompensationTheArmFalls) {
  PandaSimConfig config;
  config.gravity_compensation = false;
  PandaSim sim(model(), config);
  const double z0 = sim.tcpPoseW().translation().z();
  for (int k = 0; k < 300; ++k) {
    sim.step(zeroTorques());
  }
  EXPECT_FALSE(sim.failed());
  EXPECT_LT(sim.tcpPoseW().translation().z(), z0 - 0.01);
}

TEST(PandaSim, JointPdHoldsPoseUnderOwnWeight) {
  PandaSim sim(model());
  const Vector7d q_d = sim.q();
  const Eigen::Vector3d p_d = sim.tcpPoseW().translation();
  // Start 0.03 rad away on every joint; it must settle and then hold within 1 mm.
  sim.reset(q_d + Vector7d::Constant(0.03));
  ASSERT_GT((sim.tcpPoseW().translation() - p_d).norm(), 0.01);
  double worst_hold = 0.0;
  for (int k = 0; k < 3000; ++k) {
    sim.step(jointPd(sim, q_d));
    if (k >= 1000) {
      worst_hold = std::max(worst_hold, (sim.tcpPoseW().translation() - p_d).norm());
    }
  }
  EXPECT_FALSE(sim.failed());
  EXPECT_LT(worst_hold, 1e-3);
}

TEST(PandaSim, ImpedanceControlledPandaHoldsPoseUnderOwnWeight) {
  PandaSim sim(model());
  CartesianImpedanceController controller;
  controller.setTarget(toCartesianTarget(sim.readState()));
  const Eigen::Vector3d p_d = sim.tcpPoseW().translation();

  // Held at the target for 2 s under its own weight.
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    sim.step(controller.update(sim.readState(), sim.config().dt));
    worst = std::max(worst, (sim.tcpPoseW().translation() - p_d).norm());
  }
  EXPECT_FALSE(sim.failed());
  EXPECT_LT(worst, 1e-3);

  // Displaced by a few centimetres (a joint offset), it returns to within 1 mm and stays.
  Vector7d q_off = pandaReadyPosture();
  q_off(1) += 0.05;
  q_off(3) += 0.05;
  sim.reset(q_off);
  ASSERT_GT((sim.tcpPoseW().translation() - p_d).norm(), 0.01);
  double worst_late = 0.0;
  for (int k = 0; k < 4000; ++k) {
    sim.step(controller.update(sim.readState(), sim.config().dt));
    if (k >= 3000) {
      worst_late = std::max(worst_late, (sim.tcpPoseW().translation() - p_d).norm());
    }
  }
  EXPECT_FALSE(sim.failed());
  EXPECT_LT(worst_late, 1e-3);
}

TEST(PandaSim, ExternalWrenchMovesTheTcpAlongTheForce) {
  // A yawed, shifted base: the world-frame wrench must be mapped into the base frame.
  PandaSimConfig config;
  config.W_T_B =
      Eigen::Translation3d(0.5, -0.2, 0.1) * Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ());
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      PandaSim sim(model(), config);
      const Eigen::Vector3d p0 = sim.tcpPoseW().translation();
      Vector6d F = Vector6d::Zero();
      F(axis) = 10.0 * sign;
      for (int k = 0; k < 100; ++k) {
        sim.step(zeroTorques(), F);
      }
      const Eigen::Vector3d d = sim.tcpPoseW().translation() - p0;
      const Eigen::Vector3d dir = F.head<3>().normalized();
      EXPECT_GT(d.norm(), 1e-3) << "axis " << axis;
      EXPECT_GT(d.dot(dir), 0.7 * d.norm()) << "axis " << axis << " d = " << d.transpose();
    }
  }
}

TEST(PandaSim, WorldFramePosesAndTwistAreConsistent) {
  PandaSimConfig config;
  config.W_T_B =
      Eigen::Translation3d(0.3, 0.4, 0.05) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ());
  PandaSim sim(model(), config);
  const int tcp = static_cast<int>(sim.model().linkNames().size()) - 1;
  EXPECT_TRUE(sim.linkPoseW(tcp).isApprox(sim.tcpPoseW(), 1e-12));
  EXPECT_TRUE(sim.linkPoseW(0).isApprox(config.W_T_B, 1e-12));
  // Ready TCP in the world: the base pose applied to (0.3069, 0, 0.4869).
  const Eigen::Vector3d W_p = config.W_T_B * Eigen::Vector3d(0.3069, 0.0, 0.4869);
  EXPECT_LT((sim.tcpPoseW().translation() - W_p).norm(), 1e-3);
  // The twist integrates to the motion of the TCP over one small step.
  sim.reset(sim.q(), Vector7d::Constant(0.05));
  const Eigen::Vector3d p0 = sim.tcpPoseW().translation();
  const Vector6d V = sim.tcpTwistW();
  sim.step(zeroTorques());
  const Eigen::Vector3d v_fd = (sim.tcpPoseW().translation() - p0) / sim.config().dt;
  EXPECT_LT((v_fd - V.head<3>()).norm(), 1e-3 * std::max(1.0, V.head<3>().norm()));
  EXPECT_GT(V.head<3>().norm(), 1e-3);
}

TEST(PandaSim, TorqueRateIsLimitedTo1000NmPerSecond) {
  PandaSim sim(model());
  Vector7d cmd = Vector7d::Zero();
  cmd(0) = 50.0;
  cmd(4) = -5.0;
  for (int k = 1; k <= 10; ++k) {
    sim.step(toTorques(cmd));
    EXPECT_NEAR(sim.readState().tau_J_d[0], 1.0 * k, 1e-9) << "tick " << k;
    EXPECT_NEAR(sim.readState().tau_J_d[4], -std::min(1.0 * k, 5.0), 1e-9) << "tick " << k;
  }
  // Back down: the same 1 Nm per tick.
  sim.step(zeroTorques());
  EXPECT_NEAR(sim.readState().tau_J_d[0], 9.0, 1e-9);
}

TEST(PandaSim, TorqueIsLimitedIncludingGravity) {
  PandaSimConfig config;
  config.limit_torque_rate = false;
  PandaSim sim(model(), config);
  const Eigen::Map<const Vector7d> G(sim.readState().gravity.data());
  const Vector7d G0 = G;
  Vector7d cmd = Vector7d::Zero();
  cmd(0) = 200.0;   // G(0) = 0 on the vertical axis
  cmd(3) = 200.0;   // elbow, carries about 22 Nm of gravity
  cmd(5) = -100.0;  // wrist
  sim.step(toTorques(cmd));
  const Vector7d& tau = sim.motorTorque();
  EXPECT_DOUBLE_EQ(tau(0), 87.0);
  EXPECT_DOUBLE_EQ(tau(3), 87.0);
  EXPECT_DOUBLE_EQ(tau(5), -12.0);
  EXPECT_NEAR(sim.readState().tau_J_d[3], 87.0 - G0(3), 1e-9);
  EXPECT_NEAR(sim.readState().tau_J_d[5], -12.0 - G0(5), 1e-9);
  EXPECT_TRUE((tau.cwiseAbs().array() <= sim.model().limits().tau_max.array()).all());
}

TEST(PandaSim, StopsAtJointPositionLimits) {
  PandaSim sim(model());
  bool reached = false;
  for (int k = 0; k < 4000; ++k) {
    // Drive joint 1 at about +1 rad/s into its upper limit and keep pushing (5 Nm); a joint PD
    // holds the others so their swing does not pull joint 1 back off the stop.
    Torques pd = jointPd(sim, pandaReadyPosture());
    Vector7d cmd = Eigen::Map<const Vector7d>(pd.tau_J.data());
    cmd(0) = 5.0 * (1.0 - sim.dq()(0));
    sim.step(toTorques(cmd));
    ASSERT_FALSE(sim.failed()) << toString(sim.failure());
    ASSERT_LE(sim.q()(0), sim.model().limits().q_max(0));
    ASSERT_TRUE(sim.q().allFinite() && sim.dq().allFinite());
    reached = reached || sim.atJointLimit();
  }
  EXPECT_TRUE(reached);
  EXPECT_DOUBLE_EQ(sim.q()(0), sim.model().limits().q_max(0));
  EXPECT_LE(sim.dq()(0), 0.0);
}

TEST(PandaSim, NonFiniteCommandIsAFlagNotACrash) {
  PandaSim sim(model());
  const Vector7d q0 = sim.q();
  Torques cmd;
  cmd.tau_J[2] = std::nan("");
  EXPECT_NO_THROW(sim.step(cmd));
  EXPECT_EQ(sim.failure(), PandaSimFailure::non_finite_command);
  EXPECT_STREQ(toString(sim.failure()), "non_finite_command");
  sim.step(zeroTorques());  // ignored once failed
  EXPECT_TRUE(sim.q().allFinite());
  EXPECT_EQ(sim.q(), q0);
  Vector6d F = Vector6d::Zero();
  F(1) = INFINITY;
  sim.reset(q0);
  EXPECT_FALSE(sim.failed());
  sim.step(zeroTorques(), F);
  EXPECT_EQ(sim.failure(), PandaSimFailure::non_finite_command);
}

TEST(PandaSim, VelocityBlowupIsFlagged) {
  PandaSimConfig config;
  config.blowup_velocity_factor = 1.1;
  PandaSim sim(model(), config);
  Vector7d dq = Vector7d::Zero();
  dq(6) = 3.0;  // > 1.1 * 2.61 rad/s
  sim.reset(sim.q(), dq);
  const Vector7d q0 = sim.q();
  sim.step(zeroTorques());
  EXPECT_EQ(sim.failure(), PandaSimFailure::velocity_blowup);
  EXPECT_EQ(sim.q(), q0);  // the last good state is kept
}

TEST(PandaSim, SameCommandsGiveBitIdenticalStates) {
  auto run = [] {
    PandaSimConfig config;
    config.W_T_B =
        Eigen::Translation3d(0.1, 0.2, 0.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
    PandaSim sim(model(), config);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 500; ++k) {
      Vector7d tau;
      for (int i = 0; i < 7; ++i) {
        tau(i) = u(rng);
      }
      Vector6d F = Vector6d::Zero();
      F(2) = u(rng);
      sim.step(toTorques(tau), F);
    }
    return sim.readState();
  };
  const RobotState a = run();
  const RobotState b = run();
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): determinism means the same bits
  EXPECT_EQ(std::memcmp(&a, &b, sizeof(RobotState)), 0);
  EXPECT_NE(a.q, PandaSim(model()).readState().q);  // it did move
}

TEST(PandaSim, KineticEnergyIsConservedWithoutFriction) {
  // No friction, no command, gravity compensated: only M and C act, and the energy
  // 1/2 dq^T M dq stays constant if C is consistent with M (and the integrator is sound).
  PandaSimConfig config;
  config.viscous_friction.setZero();
  config.coulomb_friction.setZero();
  PandaSim sim(model(), config);
  const Vector7d dq0 = (Vector7d() << 0.3, -0.2, 0.25, 0.2, -0.3, 0.3, 0.4).finished();
  sim.reset(sim.q(), dq0);
  auto energy = [&] {
    const Eigen::Map<const Matrix7d> M(sim.readState().mass.data());
    return 0.5 * sim.dq().dot(M * sim.dq());
  };
  const double E0 = energy();
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    sim.step(zeroTorques());
    ASSERT_FALSE(sim.atJointLimit());
    worst = std::max(worst, std::abs(energy() - E0) / E0);
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_GT((sim.q() - pandaReadyPosture()).norm(), 0.1);  // it really moved
}

TEST(PandaSim, FrictionDissipatesEnergy) {
  PandaSim sim(model());
  sim.reset(sim.q(), Vector7d::Constant(0.3));
  auto energy = [&] {
    const Eigen::Map<const Matrix7d> M(sim.readState().mass.data());
    return 0.5 * sim.dq().dot(M * sim.dq());
  };
  const double E0 = energy();
  for (int k = 0; k < 2000; ++k) {
    sim.step(zeroTorques());
  }
  EXPECT_LT(energy(), 0.05 * E0);
}

TEST(PandaSim, StepDoesNotAllocate) {
  PandaSim sim(model());
  CartesianImpedanceController controller;
  controller.setTarget(toCartesianTarget(sim.readState()));
  Vector6d F = Vector6d::Zero();
  F(0) = 3.0;
  sim.step(controller.update(sim.readState(), sim.config().dt), F);  // warm up
  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 0; k < 100; ++k) {
    sim.step(controller.update(sim.readState(), sim.config().dt), F);
  }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);

  // The counter itself works.
  g_count_allocations = true;
  auto probe = std::make_unique<std::array<double, 64>>();
  g_count_allocations = false;
  EXPECT_GE(g_allocations.load(), 1);
  EXPECT_NE(probe, nullptr);
}

TEST(PandaSim, BadConfigurationIsRejectedWithTheFieldName) {
  auto message = [](const PandaSimConfig& c) -> std::string {
    try {
      PandaSim sim(model(), c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  PandaSimConfig c;
  c.dt = 0.0;
  EXPECT_NE(message(c).find("dt"), std::string::npos);
  c = PandaSimConfig{};
  c.q0(3) = 0.5;  // joint 4 must stay negative
  EXPECT_NE(message(c).find("q[3]"), std::string::npos) << message(c);
  c = PandaSimConfig{};
  c.viscous_friction(0) = -1.0;
  EXPECT_NE(message(c).find("viscous_friction"), std::string::npos);
  c = PandaSimConfig{};
  c.W_T_B.linear() = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_NE(message(c).find("W_T_B"), std::string::npos);
  EXPECT_THROW(PandaSim(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
