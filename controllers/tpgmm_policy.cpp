#include "controllers/tpgmm_policy.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace armscye {
namespace {

Eigen::Vector3d unitOr(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double n = v.norm();
  return n > 1e-12 ? Eigen::Vector3d(v / n) : fallback;
}

}  // namespace

void dressingTaskFrameAxes(const ArmPosture& in_posture, const Eigen::Vector3d& v_hint,
                           std::array<Eigen::Matrix3d, kDressingTaskFrames>& R,
                           std::array<Eigen::Vector3d, kDressingTaskFrames>& p) {
  // the same steadied bend plane as the dressing coordinate, so the comparison stays fair
  const ArmPosture posture = steadyBendPlane(in_posture, v_hint);
  const Eigen::Vector3d z = armPlaneNormal(posture, v_hint);
  const std::array<Eigen::Vector3d, kDressingTaskFrames> along = {
      posture.p_e - posture.p_s, posture.p_h - posture.p_e, posture.p_e - posture.p_h};
  p = {posture.p_s, posture.p_e, posture.p_h};
  for (int j = 0; j < kDressingTaskFrames; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    // The segments lie in the arm plane; the projection only removes rounding.
    const Eigen::Vector3d x = unitOr(along[uj] - along[uj].dot(z) * z, z.unitOrthogonal());
    R[uj].col(0) = x;
    R[uj].col(1) = z.cross(x);
    R[uj].col(2) = z;
  }
}

std::vector<TaskFrame> dressingTaskFrames(const ArmPosture& posture,
                                          const Eigen::Vector3d& v_hint) {
  std::array<Eigen::Matrix3d, kDressingTaskFrames> R;
  std::array<Eigen::Vector3d, kDressingTaskFrames> p;
  dressingTaskFrameAxes(posture, v_hint, R, p);
  std::vector<TaskFrame> frames;
  for (int j = 0; j < kDressingTaskFrames; ++j) {
    TaskFrame f{Eigen::MatrixXd::Identity(4, 4), Eigen::VectorXd::Zero(4)};
    f.A.bottomRightCorner(3, 3) = R[static_cast<std::size_t>(j)];
    f.b.tail(3) = p[static_cast<std::size_t>(j)];
    frames.push_back(std::move(f));
  }
  return frames;
}

void validateTpGmmPolicyModel(const TpGmmPolicyModel& model) {
  validateTpGmm(model.model);
  if (model.model.numFrames() != kDressingTaskFrames || model.model.dimension() != 4) {
    throw std::invalid_argument("TP-GMM policy: need 3 frames of dimension 4 (tau, x, y, z), got " +
                                std::to_string(model.model.numFrames()) + " of dimension " +
                                std::to_string(model.model.dimension()));
  }
  if (!(model.params.duration > 0.0) || !std::isfinite(model.params.duration)) {
    throw std::invalid_argument("TP-GMM policy: duration must be > 0");
  }
  if (!model.params.v_hint.allFinite() || model.params.v_hint.norm() < 1e-12) {
    throw std::invalid_argument("TP-GMM policy: v_hint must be a non-zero vector");
  }
}

TpGmmPolicy::TpGmmPolicy(TpGmmPolicyModel model) : model_(std::move(model)) {
  validateTpGmmPolicyModel(model_);
  const int k_count = model_.model.numComponents();
  for (int k = 0; k < k_count; ++k) {
    const double w = model_.model.frames[0].weights(k);
    log_w_.push_back(w > 0.0 ? std::log(w) : -INFINITY);
    for (int j = 0; j < kDressingTaskFrames; ++j) {
      const Gmm& g = model_.model.frames[static_cast<std::size_t>(j)];
      mu_.push_back(g.means.row(k).transpose());
      const Eigen::Matrix4d s = g.covariances[static_cast<std::size_t>(k)];
      lambda_.push_back(s.llt().solve(Eigen::Matrix4d::Identity()));
    }
  }
  h_.resize(static_cast<std::size_t>(k_count));
  m_.resize(static_cast<std::size_t>(k_count));
}

Eigen::Vector3d TpGmmPolicy::positionAt(const ArmPosture& posture, double tau) const {
  std::array<Eigen::Matrix3d, kDressingTaskFrames> R;
  std::array<Eigen::Vector3d, kDressingTaskFrames> p;
  dressingTaskFrameAxes(posture, model_.params.v_hint, R, p);
  const int k_count = model_.model.numComponents();
  double mx = -INFINITY;
  for (int k = 0; k < k_count; ++k) {
    // Product of the frames' Gaussians in the world. A is orthogonal, so the world precision
    // is A Lambda A^T and Lambda_w mu_w = A Lambda (mu + A^T b).
    Eigen::Matrix4d lambda = Eigen::Matrix4d::Zero();
    Eigen::Vector4d eta = Eigen::Vector4d::Zero();
    for (int j = 0; j < kDressingTaskFrames; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const auto idx = static_cast<std::size_t>(k) * kDressingTaskFrames + uj;
      Eigen::Matrix4d a = Eigen::Matrix4d::Identity();
      a.bottomRightCorner<3, 3>() = R[uj];
      Eigen::Vector4d atb = Eigen::Vector4d::Zero();
      atb.tail<3>() = R[uj].transpose() * p[uj];
      lambda.noalias() += a * lambda_[idx] * a.transpose();
      eta.noalias() += a * (lambda_[idx] * (mu_[idx] + atb));
    }
    const Eigen::LLT<Eigen::Matrix4d> llt(lambda);
    const Eigen::Matrix4d sigma = llt.solve(Eigen::Matrix4d::Identity());
    const Eigen::Vector4d mu = llt.solve(eta);
    // GMR on tau (dimension 0).
    const double s_tt = sigma(0, 0);
    const double d = tau - mu(0);
    const double lh =
        log_w_[static_cast<std::size_t>(k)] - 0.5 * std::log(s_tt) - 0.5 * d * d / s_tt;
    h_[static_cast<std::size_t>(k)] = lh;
    mx = std::max(mx, lh);
    m_[static_cast<std::size_t>(k)] = mu.tail<3>() + sigma.block<3, 1>(1, 0) * (d / s_tt);
  }
  double sum = 0.0;
  for (double& h : h_) {
    h = std::exp(h - mx);
    sum += h;
  }
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int k = 0; k < k_count; ++k) {
    x += (h_[static_cast<std::size_t>(k)] / sum) * m_[static_cast<std::size_t>(k)];
  }
  return x;
}

void TpGmmPolicy::reset(const PolicyInput& start) {
  t0_ = start.t;
  q0_ = start.q_gripper.normalized();
  started_ = true;
}

PolicyOutput TpGmmPolicy::step(const PolicyInput& in) {
  if (!started_)
    reset(in);
  PolicyOutput out;
  out.s = std::clamp((in.t - t0_) / model_.params.duration, 0.0, 1.0);
  out.x_target = positionAt(in.posture_estimate, out.s);
  out.q_target = q0_;
  out.converged = out.s >= 1.0;
  return out;
}

TpDemonstration toTpDemonstration(const Demonstration& demo, const Eigen::Vector3d& v_hint) {
  const std::size_t n = demo.x.size();
  if (n < 2 || demo.t.size() != n) {
    throw std::invalid_argument("demonstration '" + demo.name + "': needs at least 2 samples");
  }
  const double t0 = demo.t.front();
  const double span = demo.t.back() - t0;
  if (!(span > 0.0)) {
    throw std::invalid_argument("demonstration '" + demo.name + "': zero duration");
  }
  TpDemonstration out;
  out.data.resize(static_cast<Eigen::Index>(n), 4);
  for (std::size_t i = 0; i < n; ++i) {
    out.data.row(static_cast<Eigen::Index>(i)) << (demo.t[i] - t0) / span, demo.x[i].transpose();
  }
  out.frames = dressingTaskFrames(demo.posture, v_hint);
  return out;
}

ReconstructionError reconstructionError(const TpGmmPolicyModel& model, const Demonstration& demo) {
  const TpDemonstration d = toTpDemonstration(demo, model.params.v_hint);
  const TpGmmPolicy policy(model);
  ReconstructionError e{demo.name, 0.0, 0.0};
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < d.data.rows(); ++i) {
    const double err =
        (policy.positionAt(demo.posture, d.data(i, 0)) - d.data.row(i).tail<3>().transpose())
            .norm();
    sum2 += err * err;
    e.max = std::max(e.max, err);
  }
  e.rms = std::sqrt(sum2 / static_cast<double>(d.data.rows()));
  return e;
}

TpGmmTrainingResult trainTpGmmPolicy(const std::vector<Demonstration>& demos,
                                     const TpGmmTrainingConfig& config) {
  if (demos.empty())
    throw std::invalid_argument("TP-GMM training: no demonstrations");
  std::vector<TpDemonstration> data;
  double duration = 0.0;
  for (const Demonstration& d : demos) {
    data.push_back(toTpDemonstration(d, config.v_hint));
    duration += d.t.back() - d.t.front();
  }
  TpGmmTrainingResult r;
  r.selection = selectTpGmmByBic(data, config.k_min, config.k_max, config.fit, 0, config.k_limit);
  r.model.model = r.selection.best.model;
  r.model.params.duration = duration / static_cast<double>(demos.size());
  r.model.params.v_hint = config.v_hint;
  validateTpGmmPolicyModel(r.model);
  for (const Demonstration& d : demos)
    r.errors.push_back(reconstructionError(r.model, d));
  return r;
}

}  // namespace armscye
