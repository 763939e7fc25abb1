#include "controllers/optimal_stretch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armscye {
namespace {

void require(bool ok, const char* field, const char* what) {
  if (!ok) {
    throw std::invalid_argument(std::string("OptimalStretchConfig.") + field + ": " + what);
  }
}

bool finiteNonNegative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

}  // namespace

void validate(const OptimalStretchConfig& c) {
  require(finiteNonNegative(c.k_x), "k_x", "must be finite and >= 0");
  require(finiteNonNegative(c.damping_ratio_along), "damping_ratio_along",
          "must be finite and >= 0");
  require(finiteNonNegative(c.damping_perpendicular), "damping_perpendicular",
          "must be finite and >= 0");
  require(finiteNonNegative(c.rotational_stiffness), "rotational_stiffness",
          "must be finite and >= 0");
  require(finiteNonNegative(c.rotational_damping_ratio), "rotational_damping_ratio",
          "must be finite and >= 0");
  require(finiteNonNegative(c.stretch_distance), "stretch_distance", "must be finite and >= 0");
  require(finiteNonNegative(c.max_reach), "max_reach", "must be finite and >= 0 (0 = no cap)");
  require(std::isfinite(c.min_arm_span) && c.min_arm_span > 0.0, "min_arm_span",
          "must be finite and > 0");
  require(c.initial_direction.allFinite() && c.initial_direction.norm() > 1e-12,
          "initial_direction", "must be a finite non-zero vector");
  validate(c.impedance);
}

namespace {
// Validates the whole configuration before the impedance member is built from it.
const CartesianImpedanceConfig& validatedImpedance(const OptimalStretchConfig& config) {
  validate(config);
  return config.impedance;
}
}  // namespace

Eigen::Matrix3d stretchRotation(const Eigen::Vector3d& d) {
  // Columns d, b1, b2 = d x b1: right-handed, with b1 normal to d built from the coordinate
  // axis least aligned with d (well conditioned for every d, including -e_x).
  Eigen::Index i = 0;
  d.cwiseAbs().minCoeff(&i);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
  const Eigen::Vector3d b1 = (e - e.dot(d) * d).normalized();
  Eigen::Matrix3d gamma;
  gamma.col(0) = d;
  gamma.col(1) = b1;
  gamma.col(2) = d.cross(b1);
  return gamma;
}

Eigen::Matrix3d stretchStiffness(const Eigen::Vector3d& d, double k_x) {
  return k_x * d * d.transpose();
}

StretchGains stretchGains(const OptimalStretchConfig& c, const Eigen::Vector3d& d) {
  StretchGains g;
  const Eigen::Matrix3d dd_T = d * d.transpose();
  const double d_along = 2.0 * c.damping_ratio_along * std::sqrt(c.k_x);
  const double d_rot = 2.0 * c.rotational_damping_ratio * std::sqrt(c.rotational_stiffness);
  // Translation: pull along d only; critical damping along d, light damping across.
  g.stiffness.topLeftCorner<3, 3>() = c.k_x * dd_T;
  g.damping.topLeftCorner<3, 3>() =
      d_along * dd_T + c.damping_perpendicular * (Eigen::Matrix3d::Identity() - dd_T);
  // Rotation: isotropic, holds the hand orientation.
  g.stiffness.bottomRightCorner<3, 3>().diagonal().setConstant(c.rotational_stiffness);
  g.damping.bottomRightCorner<3, 3>().diagonal().setConstant(d_rot);
  return g;
}

Eigen::Vector3d stretchTarget(const OptimalStretchConfig& c, const Eigen::Vector3d& p_s,
                              const Eigen::Vector3d& p_h, const Eigen::Vector3d& d) {
  double reach = (p_h - p_s).dot(d) + c.stretch_distance;
  if (c.max_reach > 0.0 && reach > c.max_reach) {
    reach = c.max_reach;
  }
  return p_s + reach * d;
}

OptimalStretchController::OptimalStretchController(const OptimalStretchConfig& config)
    : config_(config), impedance_(validatedImpedance(config)) {
  direction_ = config_.initial_direction.normalized();
}

void OptimalStretchController::setPosture(const Eigen::Vector3d& p_s, const Eigen::Vector3d& p_h) {
  if (!p_s.allFinite() || !p_h.allFinite()) {
    return;  // keep the last posture
  }
  p_s_ = p_s;
  p_h_ = p_h;
  has_posture_ = true;
  const Eigen::Vector3d span = p_h - p_s;
  const double length = span.norm();
  if (length >= config_.min_arm_span) {
    direction_ = span / length;
    has_direction_ = true;
  }
}

void OptimalStretchController::setOrientationTarget(const Eigen::Quaterniond& orientation) {
  orientation_d_ = orientation.normalized();
  has_orientation_ = true;
}

void OptimalStretchController::holdCurrentOrientation(const RobotState& state) {
  setOrientationTarget(toCartesianTarget(state).orientation);
}

Torques OptimalStretchController::update(const RobotState& state, double dt) {
  if (!has_orientation_) {
    holdCurrentOrientation(state);
  }
  // Gains from the current direction, target on the shoulder->hand ray (or hold position).
  const StretchGains gains = stretchGains(config_, direction_);
  impedance_.setStiffness(gains.stiffness, gains.damping);
  const Eigen::Vector3d x_d = has_posture_ ? stretchTarget(config_, p_s_, p_h_, direction_)
                                           : toCartesianTarget(state).position;
  impedance_.setTarget(x_d, orientation_d_);
  return impedance_.update(state, dt);
}

}  // namespace armscye
