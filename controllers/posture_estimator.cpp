#include "controllers/posture_estimator.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace armscye {

EstimatorState initEstimator(const ArmModel& model, const ArmPosture& initial) {
  EstimatorState s;
  s.q = inverseKinematics(model, initial);
  s.posture = forwardKinematics(model, s.q);
  s.p_h_prev = initial.p_h;
  return s;
}

ArmAngles minNormStepClosedForm(const HandJacobian& J, const Eigen::Vector4d& Q_diag,
                                const Eigen::Vector3d& dp) {
  Eigen::JacobiSVD<HandJacobian> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& sv = svd.singularValues();
  Eigen::Vector4d dq_h = Eigen::Vector4d::Zero();  // J+ dp
  for (int i = 0; i < 3; ++i) {
    if (sv[i] > 1e-12) {
      dq_h += svd.matrixV().col(i) * (svd.matrixU().col(i).dot(dp) / sv[i]);
    }
  }
  const Eigen::Vector4d mu = svd.matrixV().col(3);  // J mu = 0
  const Eigen::Vector4d Q_mu = Q_diag.cwiseProduct(mu);
  return dq_h - (Q_mu.dot(dq_h) / Q_mu.dot(mu)) * mu;
}

ArmAngles minNormStep(const HandJacobian& J, const EstimatorConfig& config,
                      const Eigen::Vector3d& dp, double* min_singular_value) {
  // Weighted coordinates z = Q^1/2 dq turn (9) into a plain minimum-norm problem.
  const Eigen::Vector4d w = config.Q_diag.cwiseSqrt().cwiseInverse();  // Q^-1/2
  const HandJacobian J_w = J * w.asDiagonal();
  Eigen::JacobiSVD<HandJacobian> svd(J_w, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& sv = svd.singularValues();
  const double s_min = sv[2];
  if (min_singular_value) {
    *min_singular_value = s_min;
  }
  // Damping only below the threshold, growing smoothly to max_damping at rank loss.
  double lambda2 = 0.0;
  if (s_min < config.singular_threshold) {
    const double r = s_min / config.singular_threshold;
    lambda2 = (1.0 - r * r) * config.max_damping * config.max_damping;
  }
  Eigen::Vector4d z = Eigen::Vector4d::Zero();
  for (int i = 0; i < 3; ++i) {
    const double denom = sv[i] * sv[i] + lambda2;
    if (denom > 0.0) {
      z += svd.matrixV().col(i) * (sv[i] * svd.matrixU().col(i).dot(dp) / denom);
    }
  }
  return w.cwiseProduct(z);
}

namespace {

bool shoulderIsFree(const EstimatorConfig& config) {
  return config.Q_shoulder.allFinite();
}

// The bounded variant's step (see the header): joints and shoulder together, 3 x 3 solve.
ArmAngles shoulderStep(const HandJacobian& J, const EstimatorConfig& config,
                       const Eigen::Vector3d& dp, EstimatorState& state) {
  // pull = kappa / (1 + kappa), the share of the offset the prior asks back per tick.
  const double pull = -std::expm1(-config.tick_s / config.shoulder_return_s);
  const Eigen::Vector4d Q_inv = config.Q_diag.cwiseInverse();
  const Eigen::Vector3d Ws_inv = (config.Q_shoulder / (1.0 - pull)).cwiseInverse();
  Eigen::Matrix3d A = J * Q_inv.asDiagonal() * J.transpose();
  A.diagonal() += Ws_inv;
  const Eigen::Vector3d mu = A.ldlt().solve(dp + pull * state.o_shoulder);
  Eigen::Vector3d dy = Ws_inv.cwiseProduct(mu) - pull * state.o_shoulder;
  const double n = dy.cwiseAbs().maxCoeff();
  if (n > config.max_shoulder_step)
    dy *= config.max_shoulder_step / n;
  if (dy.allFinite())
    state.o_shoulder += dy;
  // The smallest singular value of J Q^-1/2 stays the rank diagnostic of the joints' part. The
  // LDLT above cannot give it (the prior's diagonal shifts and, unless isotropic, turns the
  // spectrum of J Q^-1 J^T), and that Gram matrix's eigenvalues give it only to ~eps sigma_max^2 /
  // sigma_min, the least accurate near rank loss, where it is read; hence its own SVD.
  const HandJacobian J_w = J * config.Q_diag.cwiseSqrt().cwiseInverse().asDiagonal();
  state.min_singular_value = Eigen::JacobiSVD<HandJacobian>(J_w).singularValues()[2];
  return Q_inv.cwiseProduct(J.transpose() * mu);
}

ArmPosture shifted(ArmPosture p, const Eigen::Vector3d& o) {
  p.p_s += o;
  p.p_e += o;
  p.p_h += o;
  return p;
}

}  // namespace

void estimateStep(const ArmModel& model, const EstimatorConfig& config, EstimatorState& state,
                  const Eigen::Vector3d& p_h) {
  const Eigen::Vector3d dp = config.feedback ? Eigen::Vector3d(p_h - state.posture.p_h)
                                             : Eigen::Vector3d(p_h - state.p_h_prev);
  const HandJacobian J = handJacobian(model, state.q);
  ArmAngles dq = shoulderIsFree(config) ? shoulderStep(J, config, dp, state)
                                        : minNormStep(J, config, dp, &state.min_singular_value);
  // A non-finite measurement must not poison the recursion: skip the step.
  if (dq.allFinite()) {
    const double n = dq.cwiseAbs().maxCoeff();
    if (n > config.max_step) {
      dq *= config.max_step / n;
    }
    state.q += dq;  // (10)
    if (config.no_hyperextension && state.q[2] < 0.0) {
      state.q[2] = 0.0;
    }
  }
  if (p_h.allFinite()) {
    state.p_h_prev = p_h;
  }
  state.posture = forwardKinematics(model, state.q);
  if (shoulderIsFree(config))
    state.posture = shifted(state.posture, state.o_shoulder);
  ++state.steps;
}

Eigen::Vector3d fitShoulderQ(const std::vector<Eigen::Vector3d>& W_p_shoulder,
                             double still_factor) {
  if (W_p_shoulder.size() < 2)
    throw std::invalid_argument("fitShoulderQ: need at least two samples of the movement");
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (std::size_t i = 1; i < W_p_shoulder.size(); ++i)
    sum_sq += (W_p_shoulder[i] - W_p_shoulder[i - 1]).cwiseAbs2();
  Eigen::Vector3d Q = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  double q_max = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (sum_sq[a] > 1e-18) {
      Q[a] = 1.0 / sum_sq[a];
      q_max = std::max(q_max, Q[a]);
    }
  }
  if (q_max == 0.0)
    return Q;  // a still shoulder: the paper's fixed one
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(Q[a]))
      Q[a] = q_max * still_factor;
  return Q;
}

Eigen::Vector4d fitQ(const std::vector<ArmAngles>& angles, double still_factor) {
  if (angles.size() < 2) {
    throw std::invalid_argument("fitQ: need at least two samples of the movement");
  }
  Eigen::Vector4d sum_sq = Eigen::Vector4d::Zero();
  for (std::size_t i = 1; i < angles.size(); ++i) {
    sum_sq += (angles[i] - angles[i - 1]).cwiseAbs2();  // (17)-(18)
  }
  Eigen::Vector4d Q = Eigen::Vector4d::Zero();
  double q_max = 0.0;
  for (int j = 0; j < 4; ++j) {
    if (sum_sq[j] > 1e-18) {
      Q[j] = 1.0 / sum_sq[j];  // (19)
      q_max = std::max(q_max, Q[j]);
    }
  }
  if (q_max == 0.0) {
    throw std::invalid_argument("fitQ: the movement has no joint motion");
  }
  for (int j = 0; j < 4; ++j) {
    if (Q[j] == 0.0) {
      Q[j] = q_max * still_factor;
    }
  }
  return Q;
}

std::vector<ArmAngles> anglesOf(const ArmModel& model, const std::vector<ArmPosture>& postures) {
  std::vector<ArmAngles> q;
  q.reserve(postures.size());
  for (const auto& p : postures) {
    q.push_back(inverseKinematics(model, p));
  }
  return q;
}

Eigen::Vector3d handInDressingFrame(const Calibration& calibration,
                                    const std::array<double, 16>& I_T_EE) {
  const Eigen::Vector3d x_I(I_T_EE[12], I_T_EE[13], I_T_EE[14]);
  return calibration.D_T_I * x_I;
}

}  // namespace armscye
