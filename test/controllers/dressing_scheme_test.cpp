// The whole scheme as one callback: the policy starts at the delay, its target reaches D's
// impedance one tick later, a monitor's veto or a non-finite target halts it, a measured
// posture replaces the estimate, and a tick allocates nothing.
#include "controllers/dressing_scheme.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#define ARMSCYE_DEFINE_COUNTING_ALLOCATOR
#include "test/controllers/impedance_test_support.hpp"

namespace armscye {
namespace {

// Moves the target 1 mm per step along +x from the gripper's start; records what it saw.
struct ScriptedLog {
  int resets = 0;
  int steps = 0;
  double t_reset = -1.0;
  PolicyInput last;
  bool emit_nan_at_step_3 = false;
};
class ScriptedPolicy final : public DressingPolicy {
 public:
  explicit ScriptedPolicy(ScriptedLog* log) : log_(log) {}
  void reset(const PolicyInput& start) override {
    ++log_->resets;
    log_->t_reset = start.t;
    x0_ = start.x_gripper;
  }
  PolicyOutput step(const PolicyInput& in) override {
    ++log_->steps;
    log_->last = in;
    PolicyOutput o;
    o.x_target = x0_ + Eigen::Vector3d(1e-3 * log_->steps, 0.0, 0.0);
    if (log_->emit_nan_at_step_3 && log_->steps == 3)
      o.x_target.x() = std::numeric_limits<double>::quiet_NaN();
    o.s = 0.1 * log_->steps;
    o.converged = log_->steps >= 5;
    return o;
  }
  std::string name() const override { return "scripted"; }
  std::unique_ptr<DressingPolicy> clone() const override {
    return std::make_unique<ScriptedPolicy>(*this);
  }

 private:
  ScriptedLog* log_;
  Eigen::Vector3d x0_ = Eigen::Vector3d::Zero();
};

// Approves `allowed` steps, then vetoes.
struct CountingMonitor final : PolicyMonitor {
  int started_calls = 0;
  int approvals = 0;
  int allowed = 1000;
  void started(const DressingPolicy&, const PolicyInput&) override { ++started_calls; }
  bool approve(const DressingPolicy&, const PolicyInput&) override { return approvals++ < allowed; }
};

struct Rig {
  test::Random rng{5};
  DressingSchemeConfig config;
  ArmPosture start = test::mannequinPosture();
  RobotState I, D;
  ScriptedLog log;
  std::unique_ptr<DressingScheme> scheme;
  explicit Rig(double start_delay_s = 0.005) {
    config.start_delay_s = start_delay_s;
    config.bimanual.calibration.D_T_I = Eigen::Translation3d(1.2, 0.0, 0.0) *
                                        Eigen::AngleAxisd(test::kPi, Eigen::Vector3d::UnitZ());
    I = test::restingStateAt(rng, config.bimanual.calibration.D_T_I.inverse() * start.p_h);
    D = test::restingStateAt(rng, start.p_h + Eigen::Vector3d(0.0, 0.0, 0.1));
    scheme = std::make_unique<DressingScheme>(config, start, I, D,
                                              std::make_unique<ScriptedPolicy>(&log));
  }
  SchemeCommand tick(int k, const ArmPosture* measured = nullptr) {
    return scheme->update(I, D, k * 1e-3, 1e-3, measured);
  }
};

TEST(DressingScheme, PolicyStartsAtTheDelayAndItsTargetActsOneTickLater) {
  Rig rig(0.005);
  for (int k = 0; k < 5; ++k) {
    const SchemeCommand c = rig.tick(k);
    EXPECT_FALSE(c.dressing) << "tick " << k;
    EXPECT_EQ(rig.log.steps, 0);
    EXPECT_NEAR((c.target.x_target - (rig.start.p_h + Eigen::Vector3d(0, 0, 0.1))).norm(), 0.0,
                1e-12);
  }
  // the torque of the start tick still pulls to the start pose (D sits there: zero error)
  const SchemeCommand c5 = rig.tick(5);
  EXPECT_TRUE(c5.dressing);
  EXPECT_TRUE(c5.started_now);
  EXPECT_EQ(rig.log.resets, 1);
  EXPECT_DOUBLE_EQ(rig.log.t_reset, 0.005);
  EXPECT_EQ(rig.log.steps, 1);
  EXPECT_NEAR(c5.target.x_target.x() - rig.D.O_T_EE[12], 1e-3, 1e-12);
  // the next tick's torque follows the new target: same as an impedance pulled 1 mm along +x
  CartesianImpedanceController ref(rig.config.bimanual.dressing);
  ref.setTarget({c5.target.x_target, c5.target.q_target});
  const Torques expected = ref.update(rig.D, 1e-3);
  const SchemeCommand c6 = rig.tick(6);
  EXPECT_FALSE(c6.started_now);
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR(c6.tau_D.tau_J[static_cast<std::size_t>(j)],
                expected.tau_J[static_cast<std::size_t>(j)], 1e-9);
  int converged_ticks = 0;
  for (int k = 7; k < 20; ++k)
    converged_ticks += rig.tick(k).converged_now ? 1 : 0;
  EXPECT_EQ(converged_ticks, 1);
  EXPECT_EQ(rig.log.resets, 1);
}

TEST(DressingScheme, MonitorSeesTheStartAndItsVetoHaltsThePolicy) {
  Rig rig(0.0);
  CountingMonitor monitor;
  monitor.allowed = 2;
  rig.scheme->setMonitor(&monitor);
  EXPECT_EQ(rig.tick(0).halt, SchemeHalt::none);
  EXPECT_EQ(monitor.started_calls, 1);
  EXPECT_EQ(rig.tick(1).halt, SchemeHalt::none);
  const SchemeCommand vetoed = rig.tick(2);
  EXPECT_EQ(vetoed.halt, SchemeHalt::vetoed);
  EXPECT_EQ(rig.log.steps, 2);  // the vetoed step never ran
  const SchemeCommand after = rig.tick(3);
  EXPECT_EQ(after.halt, SchemeHalt::vetoed);
  EXPECT_EQ(rig.log.steps, 2);
  EXPECT_EQ(monitor.approvals, 3);  // not asked again once halted
  EXPECT_NEAR((after.target.x_target - vetoed.target.x_target).norm(), 0.0, 1e-15);
}

TEST(DressingScheme, NonFiniteTargetHaltsAndKeepsTheLastFiniteOne) {
  Rig rig(0.0);
  rig.log.emit_nan_at_step_3 = true;
  rig.tick(0);
  const SchemeCommand c1 = rig.tick(1);
  const SchemeCommand c2 = rig.tick(2);
  EXPECT_EQ(c2.halt, SchemeHalt::non_finite_target);
  EXPECT_TRUE(c2.target.x_target.allFinite());
  EXPECT_NEAR((c2.target.x_target - c1.target.x_target).norm(), 0.0, 1e-15);
  for (double t : rig.tick(3).tau_D.tau_J)
    EXPECT_TRUE(std::isfinite(t));
}

TEST(DressingScheme, MeasuredPostureReplacesTheEstimateForThePolicyOnly) {
  Rig rig(0.0);
  ArmPosture measured = rig.start;
  measured.p_e += Eigen::Vector3d(0.0, 0.0, 0.03);
  const SchemeCommand c = rig.tick(0, &measured);
  EXPECT_NEAR((rig.log.last.posture_estimate.p_e - measured.p_e).norm(), 0.0, 1e-15);
  EXPECT_GT((c.estimate.p_e - measured.p_e).norm(), 0.02);  // the estimate is still reported
  EXPECT_NEAR(rig.log.last.x_gripper.x(), rig.D.O_T_EE[12], 1e-15);
  EXPECT_DOUBLE_EQ(rig.log.last.dt, 1e-3);
}

TEST(DressingScheme, TickAllocatesNothing) {
  Rig rig(0.0);
  rig.tick(0);  // the start (a monitor may allocate there; this one has none)
  const long before = g_allocations.load();
  for (int k = 1; k < 200; ++k)
    rig.tick(k);
  EXPECT_EQ(g_allocations.load() - before, 0) << "heap allocations inside the control tick";
}

// Above the limit the policy sees dt 0 and a clock stopped by the held time, and D's target gives
// way along the measured pull by the excess over the stiffness; at the limit it advances again.
TEST(DressingScheme, ForceLimitHoldsTheProgressAndGivesWayAlongThePull) {
  Rig rig(0.0);
  rig.config.force_limit_N = 5.0;
  rig.scheme = std::make_unique<DressingScheme>(rig.config, rig.start, rig.I, rig.D,
                                                std::make_unique<ScriptedPolicy>(&rig.log));
  const SchemeCommand free0 = rig.tick(0);
  EXPECT_FALSE(free0.force_limited);
  EXPECT_DOUBLE_EQ(rig.log.last.dt, 1e-3);
  rig.D.O_F_ext_hat_K = {0.0, 0.0, -8.0, 0.0, 0.0, 0.0};  // the cloth pulls 8 N down
  const SchemeCommand held1 = rig.tick(1);
  const SchemeCommand held2 = rig.tick(2);
  EXPECT_TRUE(held1.force_limited && held2.force_limited);
  EXPECT_DOUBLE_EQ(rig.log.last.dt, 0.0);
  EXPECT_NEAR(rig.log.last.t, 0.002 - 0.002, 1e-15);  // two ticks held
  // the impedance pulls towards the policy's target moved 3 N / k down
  const double k = rig.config.bimanual.dressing.stiffness(0, 0);
  CartesianImpedanceController ref(rig.config.bimanual.dressing);
  ref.setTarget(
      {held2.target.x_target + Eigen::Vector3d(0.0, 0.0, -3.0 / k), held2.target.q_target});
  const Torques expected = ref.update(rig.D, 1e-3);
  rig.D.O_F_ext_hat_K = {0.0, 0.0, -5.0, 0.0, 0.0, 0.0};  // at the limit: advance again
  const SchemeCommand free3 = rig.tick(3);
  EXPECT_FALSE(free3.force_limited);
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR(free3.tau_D.tau_J[static_cast<std::size_t>(j)],
                expected.tau_J[static_cast<std::size_t>(j)], 1e-9);
  EXPECT_DOUBLE_EQ(rig.log.last.dt, 1e-3);
  EXPECT_NEAR(rig.log.last.t, 0.003 - 0.002, 1e-15);  // the clock keeps the held time out
}

TEST(DressingScheme, NoForceLimitIsTheSchemeUnchanged) {
  Rig a(0.0), b(0.0);
  b.D.O_F_ext_hat_K = {0.0, 0.0, -50.0, 0.0, 0.0, 0.0};  // no limit: the estimate is not read
  for (int k = 0; k < 5; ++k) {
    const SchemeCommand ca = a.tick(k), cb = b.tick(k);
    EXPECT_FALSE(cb.force_limited);
    for (int j = 0; j < 7; ++j)
      EXPECT_EQ(ca.tau_D.tau_J[static_cast<std::size_t>(j)],
                cb.tau_D.tau_J[static_cast<std::size_t>(j)]);
    EXPECT_EQ(a.log.last.t, b.log.last.t);
  }
  DressingSchemeConfig bad = a.config;
  bad.force_limit_N = -1.0;
  EXPECT_THROW(DressingScheme(bad, a.start, a.I, a.D, std::make_unique<ScriptedPolicy>(&a.log)),
               std::invalid_argument);
}

TEST(DressingScheme, RejectsNoPolicy) {
  Rig rig;
  EXPECT_THROW(DressingScheme(rig.config, rig.start, rig.I, rig.D, nullptr), std::invalid_argument);
}

// The coordination gate (beyond the paper): D holds its progress at the gate until the estimated
// psi reaches psi*, the stretch settles, or the wait times out; it opens once.
Rig gatedRig(const CoordinationGate& gate) {
  Rig rig(0.0);
  rig.config.gate = gate;
  rig.scheme = std::make_unique<DressingScheme>(rig.config, rig.start, rig.I, rig.D,
                                                std::make_unique<ScriptedPolicy>(&rig.log));
  return rig;
}

TEST(DressingScheme, GateHoldsUntilTheTimeoutThenOpensForGood) {
  CoordinationGate g;
  g.psi_open_deg = 179.0;  // the resting arm (psi about 100 deg) never reaches it
  g.margin_m = 10.0;       // the gate stands before the gripper: D is at it from the start
  g.settle_s = 100.0;      // nor does it count as settled
  g.timeout_s = 0.005;
  Rig rig = gatedRig(g);
  int held = 0;
  GateOpened why = GateOpened::not_yet;
  double waited = 0.0;
  for (int k = 0; k < 20; ++k) {
    const SchemeCommand c = rig.tick(k);
    held += c.gated ? 1 : 0;
    if (c.gated) {
      EXPECT_DOUBLE_EQ(rig.log.last.dt, 0.0);  // the progress is held
    }
    if (c.gate_opened_now != GateOpened::not_yet) {
      why = c.gate_opened_now;
      waited = c.gate_wait_s;
    }
  }
  EXPECT_EQ(why, GateOpened::timeout);
  EXPECT_EQ(held, 5);
  EXPECT_NEAR(waited, 0.005, 1e-12);
  EXPECT_DOUBLE_EQ(rig.log.last.dt, 1e-3);            // open: the policy advances again
  EXPECT_NEAR(rig.log.last.t, 0.019 - 0.005, 1e-12);  // its clock leaves the wait out
}

TEST(DressingScheme, GateOpensOnPsiOrOnASettledStretch) {
  CoordinationGate g;
  g.margin_m = 10.0;
  g.psi_open_deg = 10.0;  // the estimated arm is open beyond psi*: D never waits
  Rig open = gatedRig(g);
  const SchemeCommand c0 = open.tick(0);
  EXPECT_FALSE(c0.gated);
  EXPECT_EQ(c0.gate_opened_now, GateOpened::psi_reached);
  g.psi_open_deg = 179.0;  // not reached, but the resting arm's psi does not change
  g.settle_s = 0.003;
  Rig settled = gatedRig(g);
  GateOpened why = GateOpened::not_yet;
  int held = 0;
  for (int k = 0; k < 10; ++k) {
    const SchemeCommand c = settled.tick(k);
    held += c.gated ? 1 : 0;
    if (c.gate_opened_now != GateOpened::not_yet)
      why = c.gate_opened_now;
  }
  EXPECT_EQ(why, GateOpened::stretch_settled);
  EXPECT_GT(held, 0);
  EXPECT_LE(held, 5);
  // the gate is checked: no angle beyond 180 deg, no negative times
  g.psi_open_deg = 200.0;
  EXPECT_THROW(gatedRig(g), std::invalid_argument);
  g.psi_open_deg = 150.0;
  g.timeout_s = -1.0;
  EXPECT_THROW(gatedRig(g), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
