#include "engine/sim/human_motion.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armscye {
namespace {

constexpr double kTwoPi = 6.283185307179586;

void require(bool ok, const char* what, const char* field) {
  if (!ok)
    throw std::invalid_argument(std::string(what) + ": " + field);
}

}  // namespace

bool shoulderMoves(const ShoulderMotionConfig& c) {
  return c.W_ramp.squaredNorm() > 0.0 || c.W_sway_amplitude.squaredNorm() > 0.0;
}

bool elbowTorqueActs(const ElbowTorqueConfig& c) {
  return c.torque_Nm != 0.0;
}

ShoulderKinematics shoulderKinematics(const ShoulderMotionConfig& c, double t) {
  ShoulderKinematics k;
  const double u = (t - c.ramp_start_s) / c.ramp_duration_s;
  if (u >= 1.0) {
    k.W_d = c.W_ramp;
  } else if (u > 0.0) {
    // minimum jerk s(u) and its derivatives in time
    const double T = c.ramp_duration_s;
    const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
    const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
    const double dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
    k.W_d = s * c.W_ramp;
    k.W_v = ds * c.W_ramp;
    k.W_a = dds * c.W_ramp;
  }
  if (t >= c.sway_start_s && c.W_sway_amplitude.squaredNorm() > 0.0) {
    const double w = kTwoPi / c.sway_period_s;
    const double phase = w * (t - c.sway_start_s);
    k.W_d += std::sin(phase) * c.W_sway_amplitude;
    k.W_v += w * std::cos(phase) * c.W_sway_amplitude;
    k.W_a -= w * w * std::sin(phase) * c.W_sway_amplitude;
  }
  return k;
}

double elbowTorque(const ElbowTorqueConfig& c, double t) {
  const double tau = t - c.start_s;
  if (tau <= 0.0 || c.torque_Nm == 0.0)
    return 0.0;
  if (tau < c.ramp_s)
    return c.torque_Nm * tau / c.ramp_s;
  const double fall = tau - c.ramp_s - c.hold_s;  // -inf with an endless hold
  if (fall <= 0.0)
    return c.torque_Nm;
  return fall < c.ramp_s ? c.torque_Nm * (1.0 - fall / c.ramp_s) : 0.0;
}

void validateShoulderMotion(const ShoulderMotionConfig& c) {
  const char* what = "ShoulderMotionConfig";
  require(c.W_ramp.allFinite(), what, "W_ramp must be finite");
  require(c.W_sway_amplitude.allFinite(), what, "W_sway_amplitude must be finite");
  require(std::isfinite(c.ramp_start_s) && c.ramp_start_s >= 0.0, what,
          "ramp_start_s must be finite and >= 0");
  require(std::isfinite(c.sway_start_s) && c.sway_start_s >= 0.0, what,
          "sway_start_s must be finite and >= 0");
  require(std::isfinite(c.ramp_duration_s) && c.ramp_duration_s > 0.0, what,
          "ramp_duration_s must be finite and > 0");
  require(std::isfinite(c.sway_period_s) && c.sway_period_s > 0.0, what,
          "sway_period_s must be finite and > 0");
}

void validateElbowTorque(const ElbowTorqueConfig& c) {
  const char* what = "ElbowTorqueConfig";
  require(std::isfinite(c.torque_Nm), what, "torque_Nm must be finite");
  require(std::isfinite(c.start_s) && c.start_s >= 0.0, what, "start_s must be finite and >= 0");
  require(std::isfinite(c.ramp_s) && c.ramp_s > 0.0, what, "ramp_s must be finite and > 0");
  require(!std::isnan(c.hold_s) && c.hold_s >= 0.0, what, "hold_s must be >= 0 (inf: held)");
}

}  // namespace armscye
