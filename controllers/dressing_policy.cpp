#include "controllers/dressing_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

void checkGmm3(const Gmm& g, const std::string& which) {
  try {
    validateGmm(g);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("dressing-coordinate model: " + which + ": " + e.what());
  }
  if (g.dimension() != 3) {
    throw std::invalid_argument("dressing-coordinate model: " + which +
                                " must have 3 columns (s, psi, output), has " +
                                std::to_string(g.dimension()));
  }
}

double predict(const GmrModel<2, 1>& m, GmrWorkspace<2, 1>& ws, double s, double psi) {
  Eigen::Matrix<double, 1, 1> out;
  gmr(m, ws, Eigen::Vector2d(s, psi), out);
  return out(0);
}

}  // namespace

void validateDressingCoordinateModel(const DressingCoordinateModel& model) {
  const DressingCoordinateParams& p = model.params;
  if (!(p.progress_rate > 0.0) || !std::isfinite(p.progress_rate)) {
    throw std::invalid_argument("dressing-coordinate model: progress_rate must be > 0");
  }
  if (!(p.l_min >= 0.0 && p.l_min <= p.l_max) || !std::isfinite(p.l_max)) {
    throw std::invalid_argument("dressing-coordinate model: need 0 <= l_min <= l_max");
  }
  if (!std::isfinite(p.s_target) || !(p.converged_tolerance >= 0.0)) {
    throw std::invalid_argument("dressing-coordinate model: bad s_target or converged_tolerance");
  }
  if (!p.v_hint.allFinite() || p.v_hint.norm() < 1e-12) {
    throw std::invalid_argument("dressing-coordinate model: v_hint must be a non-zero vector");
  }
  if (!(p.curve.plane_blend_sin >= 0.0 && p.curve.plane_blend_sin < 1.0)) {
    throw std::invalid_argument("dressing-coordinate model: plane_blend_sin must be in [0, 1)");
  }
  checkGmm3(model.delta_l, "delta_l");
  checkGmm3(model.delta_theta, "delta_theta");
  if (model.dz)
    checkGmm3(*model.dz, "dz");
}

DressingCoordinatePolicy::DressingCoordinatePolicy(DressingCoordinateModel model)
    : model_(std::move(model)) {
  validateDressingCoordinateModel(model_);
  gmr_l_ = makeGmr<2, 1>(model_.delta_l, {0, 1}, {2});
  gmr_theta_ = makeGmr<2, 1>(model_.delta_theta, {0, 1}, {2});
  ws_l_ = GmrWorkspace<2, 1>(gmr_l_);
  ws_theta_ = GmrWorkspace<2, 1>(gmr_theta_);
  if (model_.dz) {
    gmr_z_ = makeGmr<2, 1>(*model_.dz, {0, 1}, {2});
    ws_z_ = GmrWorkspace<2, 1>(gmr_z_);
  }
}

void DressingCoordinatePolicy::reset(const PolicyInput& start) {
  const DressingFrame frame =
      makeDressingFrame(start.posture_estimate, model_.params.v_hint, model_.params.curve);
  start_ = toDressingCoordinate(frame, start.x_gripper);
  s_ = start_.s;
  q0_ = start.q_gripper.normalized();
  started_ = true;
}

PolicyOutput DressingCoordinatePolicy::step(const PolicyInput& in) {
  if (!started_)
    reset(in);
  const DressingCoordinateParams& p = model_.params;
  // Progress dynamics (20), then the learned offsets at (s, psi) of the estimated posture.
  s_ = progressStep(s_, p.s_target, p.progress_rate * in.dt);
  const DressingFrame frame = makeDressingFrame(in.posture_estimate, p.v_hint, p.curve);
  const double dl = predict(gmr_l_, ws_l_, s_, frame.psi);
  const double dtheta = predict(gmr_theta_, ws_theta_, s_, frame.psi);
  const double dz = model_.dz ? predict(gmr_z_, ws_z_, s_, frame.psi) : 0.0;
  PolicyOutput out;
  out.s = s_;
  const double l = std::clamp(start_.l + dl, p.l_min, p.l_max);
  out.x_target = fromDressingCoordinate(frame, {s_, l, start_.theta + dtheta});
  out.q_target = q0_ * Eigen::Quaterniond(Eigen::AngleAxisd(dz, Eigen::Vector3d::UnitZ()));
  out.converged = std::abs(p.s_target - s_) <= p.converged_tolerance;
  return out;
}

double twistAboutZ(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond rel = q0.normalized().conjugate() * q.normalized();
  return wrapAngle(2.0 * std::atan2(rel.z(), rel.w()));
}

Eigen::MatrixXd dressingCoordinateSamples(const Demonstration& demo,
                                          const DressingCoordinateParams& params) {
  const std::size_t n = demo.x.size();
  if (n < 2 || demo.t.size() != n || demo.q.size() != n) {
    throw std::invalid_argument("demonstration '" + demo.name +
                                "': needs at least 2 samples with t, x and q each");
  }
  const DressingFrame frame = makeDressingFrame(demo.posture, params.v_hint, params.curve);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(n), 5);
  const DressingCoordinate c0 = toDressingCoordinate(frame, demo.x[0]);
  double theta_prev = c0.theta;
  double dtheta = 0.0;
  double z_prev = 0.0;
  double dz = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const DressingCoordinate c = toDressingCoordinate(frame, demo.x[i]);
    // Unwrap theta and dz along the motion so the deltas are continuous.
    dtheta += wrapAngle(c.theta - theta_prev);
    theta_prev = c.theta;
    const double z = twistAboutZ(demo.q[0], demo.q[i]);
    dz += wrapAngle(z - z_prev);
    z_prev = z;
    out.row(static_cast<Eigen::Index>(i)) << c.s, frame.psi, c.l - c0.l, dtheta, dz;
  }
  return out;
}

ReconstructionError reconstructionError(const DressingCoordinateModel& model,
                                        const Demonstration& demo) {
  const Eigen::MatrixXd samples = dressingCoordinateSamples(demo, model.params);
  const DressingFrame frame =
      makeDressingFrame(demo.posture, model.params.v_hint, model.params.curve);
  const DressingCoordinate c0 = toDressingCoordinate(frame, demo.x[0]);
  const auto gl = makeGmr<2, 1>(model.delta_l, {0, 1}, {2});
  const auto gt = makeGmr<2, 1>(model.delta_theta, {0, 1}, {2});
  GmrWorkspace<2, 1> wl(gl), wt(gt);
  ReconstructionError e{demo.name, 0.0, 0.0};
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const double s = samples(i, 0);
    const double l =
        std::clamp(c0.l + predict(gl, wl, s, frame.psi), model.params.l_min, model.params.l_max);
    const double theta = c0.theta + predict(gt, wt, s, frame.psi);
    const double err =
        (fromDressingCoordinate(frame, {s, l, theta}) - demo.x[static_cast<std::size_t>(i)]).norm();
    sum2 += err * err;
    e.max = std::max(e.max, err);
  }
  e.rms = std::sqrt(sum2 / static_cast<double>(samples.rows()));
  return e;
}

DressingTrainingResult trainDressingCoordinatePolicy(const std::vector<Demonstration>& demos,
                                                     const DressingTrainingConfig& config) {
  if (demos.empty())
    throw std::invalid_argument("dressing-coordinate training: no demonstrations");
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index n = 0;
  double s_end_max = -std::numeric_limits<double>::infinity();
  for (const Demonstration& d : demos) {
    parts.push_back(dressingCoordinateSamples(d, config.params));
    n += parts.back().rows();
    s_end_max = std::max(s_end_max, parts.back()(parts.back().rows() - 1, 0));
  }
  Eigen::MatrixXd all(n, 5);
  Eigen::Index row = 0;
  for (const Eigen::MatrixXd& p : parts) {
    all.middleRows(row, p.rows()) = p;
    row += p.rows();
  }
  auto columns = [&](int out) {
    Eigen::MatrixXd m(n, 3);
    m << all.col(0), all.col(1), all.col(out);
    return m;
  };
  if (!(config.psi_variance >= 0.0)) {
    throw std::invalid_argument("dressing-coordinate training: psi_variance must be >= 0");
  }
  GmmFitConfig fit = config.fit;
  fit.reg_covar_dims = {0.0, config.psi_variance, 0.0};
  DressingTrainingResult r;
  r.model.params = config.params;
  if (config.s_target_from_demos) {
    r.model.params.s_target = s_end_max;
  }
  r.delta_l = selectByBic(columns(2), config.k_min, config.k_max, fit, config.k_limit);
  r.delta_theta = selectByBic(columns(3), config.k_min, config.k_max, fit, config.k_limit);
  r.model.delta_l = r.delta_l.best.model;
  r.model.delta_theta = r.delta_theta.best.model;
  if (config.fit_dz) {
    r.dz = selectByBic(columns(4), config.k_min, config.k_max, fit, config.k_limit);
    r.model.dz = r.dz.best.model;
  }
  validateDressingCoordinateModel(r.model);
  for (const Demonstration& d : demos)
    r.errors.push_back(reconstructionError(r.model, d));
  return r;
}

}  // namespace armscye
