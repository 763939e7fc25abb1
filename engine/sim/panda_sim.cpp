#include "engine/sim/panda_sim.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace armscye {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument("PandaSimConfig: " + what);
  }
}

std::shared_ptr<const PandaModel> requireModel(std::shared_ptr<const PandaModel> model) {
  if (!model) {
    throw std::invalid_argument("PandaSim: model must not be null");
  }
  return model;
}

void requireWithinLimits(const PandaModel& model, const Vector7d& q, const Vector7d& dq,
                         const char* name) {
  const PandaJointLimits& l = model.limits();
  for (int i = 0; i < kPandaDof; ++i) {
    if (!std::isfinite(q(i)) || q(i) < l.q_min(i) || q(i) > l.q_max(i)) {
      throw std::invalid_argument(std::string("PandaSim: ") + name + "[" + std::to_string(i) +
                                  "] = " + std::to_string(q(i)) + " rad is outside [" +
                                  std::to_string(l.q_min(i)) + ", " + std::to_string(l.q_max(i)) +
                                  "]");
    }
  }
  if (!dq.allFinite()) {
    throw std::invalid_argument(std::string("PandaSim: velocity for ") + name + " must be finite");
  }
}

Eigen::Vector3d gravityInBase(const PandaSimConfig& config) {
  require(config.W_T_B.matrix().allFinite(), "W_T_B must be finite");
  const Eigen::Matrix3d R = config.W_T_B.linear();
  require((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0.0,
          "W_T_B rotation must be a proper rotation");
  require(config.W_g.allFinite(), "W_g must be finite");
  return R.transpose() * config.W_g;
}

// Friction as a non-negative equivalent damping b(dq) per joint: viscous plus the Coulomb
// term's f tanh(|dq|/v0) / |dq|, whose limit at dq = 0 is f / v0.
Vector7d frictionDamping(const PandaSimConfig& config, const Vector7d& dq) {
  Vector7d b = config.viscous_friction;
  for (int i = 0; i < kPandaDof; ++i) {
    const double v0 = config.coulomb_velocity(i);
    const double v = std::abs(dq(i)) / v0;
    const double coulomb = v < 1e-8 ? 1.0 : std::tanh(v) / v;
    b(i) += config.coulomb_friction(i) * coulomb / v0;
  }
  return b;
}

// Inelastic stop at the joint position limits; true when a joint is held at one.
bool stopAtJointLimits(const PandaJointLimits& limits, Vector7d& q, Vector7d& dq) {
  bool at_limit = false;
  for (int i = 0; i < kPandaDof; ++i) {
    if (q(i) > limits.q_max(i)) {
      q(i) = limits.q_max(i);
      dq(i) = std::min(dq(i), 0.0);
      at_limit = true;
    } else if (q(i) < limits.q_min(i)) {
      q(i) = limits.q_min(i);
      dq(i) = std::max(dq(i), 0.0);
      at_limit = true;
    }
  }
  return at_limit;
}

}  // namespace

const char* toString(PandaSimFailure failure) {
  switch (failure) {
    case PandaSimFailure::none:
      return "none";
    case PandaSimFailure::non_finite_command:
      return "non_finite_command";
    case PandaSimFailure::non_finite_state:
      return "non_finite_state";
    case PandaSimFailure::velocity_blowup:
      return "velocity_blowup";
  }
  return "unknown";
}

PandaSim::PandaSim(std::shared_ptr<const PandaModel> model, const PandaSimConfig& config)
    : model_(requireModel(std::move(model))),
      config_(config),
      data_(*model_, gravityInBase(config)),
      R_BW_(config.W_T_B.linear().transpose()) {
  require(std::isfinite(config.dt) && config.dt > 0.0, "dt must be finite and > 0");
  require(config.viscous_friction.allFinite() && config.viscous_friction.minCoeff() >= 0.0,
          "viscous_friction must be finite and >= 0");
  require(config.coulomb_friction.allFinite() && config.coulomb_friction.minCoeff() >= 0.0,
          "coulomb_friction must be finite and >= 0");
  require(config.coulomb_velocity.allFinite() && config.coulomb_velocity.minCoeff() > 0.0,
          "coulomb_velocity must be finite and > 0");
  require(std::isfinite(config.blowup_velocity_factor) && config.blowup_velocity_factor > 1.0,
          "blowup_velocity_factor must be finite and > 1");
  reset(config.q0);
}

void PandaSim::reset(const Vector7d& q, const Vector7d& dq) {
  requireWithinLimits(*model_, q, dq, "q");
  q_ = q;
  dq_ = dq;
  tau_cmd_.setZero();
  tau_motor_.setZero();
  time_ = 0.0;
  failure_ = PandaSimFailure::none;
  at_limit_ = false;
  refreshState();
  state_.O_F_ext_hat_K.fill(0.0);
  if (config_.gravity_compensation) {
    tau_motor_ = Eigen::Map<const Vector7d>(state_.gravity.data());
  }
}

void PandaSim::refreshState() {
  computeRobotState(*model_, data_, q_, dq_, state_);
  Eigen::Map<Vector7d>(state_.tau_J_d.data()) = tau_cmd_;
}

Eigen::Isometry3d PandaSim::tcpPoseW() const {
  return config_.W_T_B * isometryFromColumnMajor(state_.O_T_EE);
}

Vector6d PandaSim::tcpTwistW() const {
  const Eigen::Map<const Jacobian6x7> J(state_.zero_jacobian.data());
  const Vector6d V_B = J * dq_;
  Vector6d V_W;
  V_W.head<3>() = config_.W_T_B.linear() * V_B.head<3>();
  V_W.tail<3>() = config_.W_T_B.linear() * V_B.tail<3>();
  return V_W;
}

Eigen::Isometry3d PandaSim::linkPoseW(int frame) {
  return config_.W_T_B * linkPose(*model_, data_, q_, frame);
}

void PandaSim::step(const Torques& cmd, const Vector6d& F_ext_W) {
  if (failed()) {
    return;
  }
  const PandaJointLimits& limits = model_->limits();
  const double dt = config_.dt;
  const Eigen::Map<const Vector7d> tau_in(cmd.tau_J.data());
  if (!tau_in.allFinite() || !F_ext_W.allFinite()) {
    failure_ = PandaSimFailure::non_finite_command;
    return;
  }

  // Dynamics at the current state, computed by the previous refreshState().
  const Eigen::Map<const Matrix7d> M(state_.mass.data());
  const Eigen::Map<const Vector7d> C(state_.coriolis.data());
  const Eigen::Map<const Vector7d> G(state_.gravity.data());
  const Eigen::Map<const Jacobian6x7> J(state_.zero_jacobian.data());

  // 1. Torque-rate limit on the command (gravity excluded, like libfranka's tau_J_d).
  Vector7d tau_c = tau_in;
  if (config_.limit_torque_rate) {
    const Vector7d max_step = limits.dtau_max * dt;
    tau_c = tau_cmd_ + (tau_c - tau_cmd_).cwiseMax(-max_step).cwiseMin(max_step);
  }

  // 2. Firmware gravity compensation, then the joint torque limit on the motor torque.
  Vector7d G_comp = Vector7d::Zero();
  if (config_.gravity_compensation) {
    G_comp = G;
  }
  const Vector7d tau_motor = (tau_c + G_comp).cwiseMax(-limits.tau_max).cwiseMin(limits.tau_max);
  const Vector7d tau_applied = tau_motor - G_comp;

  // 3. External TCP wrench, world -> base frame, through J^T.
  Vector6d F_B;
  F_B.head<3>() = R_BW_ * F_ext_W.head<3>();
  F_B.tail<3>() = R_BW_ * F_ext_W.tail<3>();
  const Vector7d tau_ext = J.transpose() * F_B;

  // 4. Friction as a non-negative equivalent damping b(dq), taken implicitly below.
  const Vector7d b = frictionDamping(config_, dq_);

  // 5. (M + dt B) dq+ = M dq + dt (tau_motor - G - C + tau_ext); q+ = q + dt dq+.
  Matrix7d A = M;
  A.diagonal() += dt * b;
  const Vector7d rhs = M * dq_ + dt * (tau_motor - G - C + tau_ext);
  const Eigen::LDLT<Matrix7d> ldlt(A);
  Vector7d dq_next = ldlt.solve(rhs);
  Vector7d q_next = q_ + dt * dq_next;

  // 6. Inelastic stop at the joint position limits.
  const bool at_limit = stopAtJointLimits(limits, q_next, dq_next);

  // Blow-up check before the state is committed, so a failed robot keeps its last good state.
  if (ldlt.info() != Eigen::Success || !q_next.allFinite() || !dq_next.allFinite()) {
    failure_ = PandaSimFailure::non_finite_state;
    return;
  }
  if ((dq_next.cwiseAbs().array() > config_.blowup_velocity_factor * limits.dq_max.array()).any()) {
    failure_ = PandaSimFailure::velocity_blowup;
    return;
  }

  // 7. Commit and recompute the state the next controller tick sees.
  q_ = q_next;
  dq_ = dq_next;
  tau_cmd_ = tau_applied;
  tau_motor_ = tau_motor;
  at_limit_ = at_limit;
  time_ += dt;
  refreshState();
  // What the robot's torque sensors attribute to the environment in this tick: the applied TCP
  // wrench itself (the firmware's estimate without its sensor noise), seen from the next tick.
  Eigen::Map<Vector6d>(state_.O_F_ext_hat_K.data()) = F_B;
}

}  // namespace armscye
