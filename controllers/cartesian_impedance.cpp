#include "controllers/cartesian_impedance.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace armscye {
namespace {

using Eigen::Map;

void require(bool ok, const char* field, const char* what) {
  if (!ok) {
    throw std::invalid_argument(std::string("CartesianImpedanceConfig.") + field + ": " + what);
  }
}

// Symmetric (to a relative tolerance) and positive semi-definite.
bool symmetricPsd(const Matrix6d& m) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return false;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(m, Eigen::EigenvaluesOnly);
  return eig.eigenvalues().minCoeff() >= -1e-9 * scale;
}

}  // namespace

Matrix6d diagonalStiffness(double k_trans, double k_rot) {
  Matrix6d k = Matrix6d::Zero();
  k.diagonal() << k_trans, k_trans, k_trans, k_rot, k_rot, k_rot;
  return k;
}

Matrix6d criticalDamping(const Matrix6d& stiffness) {
  // Diagonal K: per-axis 2 sqrt(k_ii), exactly as libfranka's example.
  if ((stiffness - Matrix6d(stiffness.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0) {
    return Matrix6d(2.0 * stiffness.diagonal().cwiseMax(0.0).cwiseSqrt().asDiagonal());
  }
  // General symmetric K: 2 V sqrt(max(Lambda, 0)) V^T.
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (stiffness + stiffness.transpose()));
  const Vector6d root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return 2.0 * eig.eigenvectors() * root.asDiagonal() * eig.eigenvectors().transpose();
}

void validate(const CartesianImpedanceConfig& c) {
  require(c.stiffness.allFinite(), "stiffness", "not finite");
  require(symmetricPsd(c.stiffness), "stiffness", "not symmetric positive semi-definite");
  require(c.damping.allFinite(), "damping", "not finite");
  require(symmetricPsd(c.damping), "damping", "not symmetric positive semi-definite");
  require(std::isfinite(c.nullspace_stiffness) && c.nullspace_stiffness >= 0.0,
          "nullspace_stiffness", "must be finite and >= 0");
  require(c.q_d_nullspace.allFinite(), "q_d_nullspace", "not finite");
  require(std::isfinite(c.singular_damping) && c.singular_damping >= 0.0, "singular_damping",
          "must be finite and >= 0");
  require(!std::isnan(c.max_torque_rate) && c.max_torque_rate >= 0.0, "max_torque_rate",
          "must be >= 0 (+infinity disables)");
  require(c.torque_limits.allFinite() && (c.torque_limits.array() > 0.0).all(), "torque_limits",
          "must be finite and > 0");
}

Vector6d poseError(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
                   const CartesianTarget& target) {
  Vector6d error;
  error.head<3>() = position - target.position;
  // Same hemisphere as the target, so the error takes the short way round.
  Eigen::Quaterniond q = orientation;
  if (target.orientation.coeffs().dot(q.coeffs()) < 0.0) {
    q.coeffs() = -q.coeffs();
  }
  // Error quaternion in the end-effector frame, its vector part rotated to the base frame.
  const Eigen::Quaterniond error_quaternion = q.inverse() * target.orientation;
  error.tail<3>() = -(q.toRotationMatrix() * error_quaternion.vec());
  return error;
}

Vector6d poseError(const RobotState& state, const CartesianTarget& target) {
  const Map<const Eigen::Matrix4d> O_T_EE(state.O_T_EE.data());
  const Eigen::Matrix3d R = O_T_EE.topLeftCorner<3, 3>();
  return poseError(O_T_EE.topRightCorner<3, 1>(), Eigen::Quaterniond(R), target);
}

Vector7d saturateTorqueRate(const Vector7d& tau, const Vector7d& tau_J_d, double max_torque_rate,
                            double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    return tau_J_d;
  }
  const double delta = max_torque_rate * dt;
  if (!(delta < std::numeric_limits<double>::infinity())) {
    return tau;
  }
  return tau_J_d + (tau - tau_J_d).cwiseMax(-delta).cwiseMin(delta);
}

ImpedanceTerms computeImpedance(const CartesianImpedanceConfig& config,
                                const CartesianTarget& target, const RobotState& state, double dt) {
  const Map<const Vector7d> q(state.q.data());
  const Map<const Vector7d> dq(state.dq.data());
  const Map<const Vector7d> tau_J_d(state.tau_J_d.data());
  const Map<const Vector7d> coriolis(state.coriolis.data());
  const Map<const Jacobian6x7> J(state.zero_jacobian.data());
  const Map<const Matrix7d> M(state.mass.data());

  ImpedanceTerms t;
  t.error = poseError(state, target);

  // Task space: F = -K e - D (J dq), tau_task = J^T F.
  t.wrench = -config.stiffness * t.error - config.damping * (J * dq);
  t.tau_task = J.transpose() * t.wrench;

  // Nullspace posture torque, projected by (I - J^T J^T#).
  const double k_ns = config.nullspace_stiffness;
  if (k_ns > 0.0) {
    const Vector7d z = k_ns * (config.q_d_nullspace - q) - 2.0 * std::sqrt(k_ns) * dq;
    const double lambda2 = config.singular_damping * config.singular_damping;
    t.projector_used = config.projector;
    if (config.projector == NullspaceProjector::dynamically_consistent) {
      // With M = L L^T and Y = L^-1 J^T: Lambda^-1 = Y^T Y, J M^-1 z = Y^T (L^-1 z);
      // tau_ns = z - J^T Lambda (J M^-1 z).
      const Eigen::LLT<Matrix7d> mass_llt(M);
      if (mass_llt.info() == Eigen::Success && M.allFinite()) {
        Eigen::Matrix<double, 7, 6> Y = J.transpose();
        mass_llt.matrixL().solveInPlace(Y);
        // A copy on purpose: solveInPlace() writes through its const reference.
        Vector7d w = z;  // NOLINT(performance-unnecessary-copy-initialization)
        mass_llt.matrixL().solveInPlace(w);
        Matrix6d lambda_inv = Y.transpose() * Y;
        lambda_inv.diagonal().array() += lambda2;
        const Eigen::LLT<Matrix6d> lambda_llt(lambda_inv);
        t.tau_nullspace = z - J.transpose() * lambda_llt.solve(Y.transpose() * w);
      } else {
        t.projector_used = NullspaceProjector::pseudo_inverse;
      }
    }
    if (t.projector_used == NullspaceProjector::pseudo_inverse) {
      // pinv(J^T) = (J J^T + lambda^2 I)^-1 J; tau_ns = z - J^T pinv(J^T) z.
      Matrix6d gram = J * J.transpose();
      gram.diagonal().array() += lambda2;
      const Eigen::LLT<Matrix6d> gram_llt(gram);
      t.tau_nullspace = z - J.transpose() * gram_llt.solve(J * z);
    }
  }

  // Coriolis compensation; gravity is the firmware's.
  t.tau_coriolis = coriolis;
  t.tau_unsaturated = t.tau_task + t.tau_nullspace + t.tau_coriolis;

  // Torque limits, then the rate limit against the last command.
  Vector7d tau = t.tau_unsaturated;
  if (config.limit_torque) {
    tau = tau.cwiseMax(-config.torque_limits).cwiseMin(config.torque_limits);
  }
  t.finite = tau.allFinite() && tau_J_d.allFinite();
  t.tau_command = t.finite ? saturateTorqueRate(tau, tau_J_d, config.max_torque_rate, dt)
                           : Vector7d(tau_J_d.allFinite() ? Vector7d(tau_J_d) : Vector7d::Zero());
  return t;
}

CartesianImpedanceController::CartesianImpedanceController(const CartesianImpedanceConfig& config)
    : config_(config) {
  validate(config_);
}

void CartesianImpedanceController::setConfig(const CartesianImpedanceConfig& config) {
  validate(config);
  config_ = config;
}

void CartesianImpedanceController::setTarget(const CartesianTarget& target) {
  setTarget(target.position, target.orientation);
}

void CartesianImpedanceController::setTarget(const Eigen::Vector3d& position,
                                             const Eigen::Quaterniond& orientation) {
  target_.position = position;
  target_.orientation = orientation.normalized();
}

void CartesianImpedanceController::setStiffness(const Matrix6d& stiffness,
                                                const Matrix6d& damping) {
  config_.stiffness = stiffness;
  config_.damping = damping;
}

void CartesianImpedanceController::setNullspaceTarget(const Vector7d& q_d_nullspace) {
  config_.q_d_nullspace = q_d_nullspace;
}

Torques CartesianImpedanceController::update(const RobotState& state, double dt) {
  last_ = computeImpedance(config_, target_, state, dt);
  Torques out;
  Map<Vector7d>(out.tau_J.data()) = last_.tau_command;
  return out;
}

CartesianTarget toCartesianTarget(const RobotState& state) {
  const Map<const Eigen::Matrix4d> O_T_EE(state.O_T_EE.data());
  CartesianTarget target;
  target.position = O_T_EE.topRightCorner<3, 1>();
  const Eigen::Matrix3d R = O_T_EE.topLeftCorner<3, 3>();
  target.orientation = Eigen::Quaterniond(R).normalized();
  return target;
}

}  // namespace armscye
