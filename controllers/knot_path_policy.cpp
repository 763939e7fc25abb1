#include "controllers/knot_path_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace armscye {

void validateKnotPath(const KnotPath& path) {
  if (path.s.empty())
    throw std::invalid_argument("knot path: no knots");
  if (path.delta_l.size() != path.s.size() || path.delta_theta.size() != path.s.size()) {
    throw std::invalid_argument("knot path: s, delta_l and delta_theta need the same length (" +
                                std::to_string(path.s.size()) + ", " +
                                std::to_string(path.delta_l.size()) + ", " +
                                std::to_string(path.delta_theta.size()) + ")");
  }
  for (std::size_t i = 0; i < path.s.size(); ++i) {
    if (!std::isfinite(path.s[i]) || !std::isfinite(path.delta_l[i]) ||
        !std::isfinite(path.delta_theta[i]))
      throw std::invalid_argument("knot path: knot " + std::to_string(i) + " is not finite");
    if (i > 0 && !(path.s[i] > path.s[i - 1]))
      throw std::invalid_argument("knot path: s must increase strictly (knot " + std::to_string(i) +
                                  ")");
  }
}

Eigen::Vector2d knotOffsets(const KnotPath& path, double s) {
  const std::size_t n = path.s.size();
  if (s <= path.s.front())
    return {path.delta_l.front(), path.delta_theta.front()};
  if (s >= path.s.back())
    return {path.delta_l.back(), path.delta_theta.back()};
  // First knot above s; s lies in [s[i-1], s[i]).
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(path.s.begin(), path.s.end(), s) - path.s.begin());
  const std::size_t j = std::min(i, n - 1);
  const double w = (s - path.s[j - 1]) / (path.s[j] - path.s[j - 1]);
  return {(1.0 - w) * path.delta_l[j - 1] + w * path.delta_l[j],
          (1.0 - w) * path.delta_theta[j - 1] + w * path.delta_theta[j]};
}

KnotPathPolicy::KnotPathPolicy(KnotPath path, DressingCoordinateParams params)
    : path_(std::move(path)), params_(std::move(params)) {
  validateKnotPath(path_);
  if (!(params_.progress_rate > 0.0) || !(params_.l_max >= params_.l_min))
    throw std::invalid_argument("knot path policy: needs progress_rate > 0 and l_max >= l_min");
}

void KnotPathPolicy::reset(const PolicyInput& start) {
  const DressingFrame frame =
      makeDressingFrame(start.posture_estimate, params_.v_hint, params_.curve);
  start_ = toDressingCoordinate(frame, start.x_gripper);
  s_ = start_.s;
  q0_ = start.q_gripper.normalized();
  started_ = true;
}

PolicyOutput KnotPathPolicy::step(const PolicyInput& in) {
  if (!started_)
    reset(in);
  s_ = progressStep(s_, params_.s_target, params_.progress_rate * in.dt);
  const DressingFrame frame = makeDressingFrame(in.posture_estimate, params_.v_hint, params_.curve);
  const Eigen::Vector2d d = knotOffsets(path_, s_);
  PolicyOutput out;
  out.s = s_;
  const double l = std::clamp(start_.l + d.x(), params_.l_min, params_.l_max);
  out.x_target = fromDressingCoordinate(frame, {s_, l, start_.theta + d.y()});
  out.q_target = q0_;
  out.converged = std::abs(params_.s_target - s_) <= params_.converged_tolerance;
  return out;
}

}  // namespace armscye
