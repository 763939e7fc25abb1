#include "engine/sim/soft_hand.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armscye {

void validate(const SoftHandConfig& config) {
  auto check = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0) {
      throw std::invalid_argument(std::string("SoftHandConfig.") + name +
                                  " must be finite and >= 0, got " + std::to_string(v));
    }
  };
  check(config.stiffness, "stiffness");
  check(config.damping, "damping");
  check(config.max_force, "max_force");
  check(config.release_stretch, "release_stretch");
  if (!config.EE_p_hand.allFinite()) {
    throw std::invalid_argument("SoftHandConfig.EE_p_hand must be finite");
  }
}

Eigen::Vector3d softHandGraspPoint(const SoftHandConfig& config, const Eigen::Isometry3d& W_T_EE) {
  return W_T_EE * config.EE_p_hand;
}

SoftHandForce softHandForce(const SoftHandConfig& config, const Eigen::Isometry3d& W_T_EE,
                            const Eigen::Matrix<double, 6, 1>& W_twist_EE,
                            const Eigen::Vector3d& W_p_h, const Eigen::Vector3d& W_v_h) {
  SoftHandForce out;
  // Grasp point and its velocity (rigid offset from the TCP)
  const Eigen::Vector3d W_r = W_T_EE.linear() * config.EE_p_hand;
  const Eigen::Vector3d p_g = W_T_EE.translation() + W_r;
  const Eigen::Vector3d v_g = W_twist_EE.head<3>() + W_twist_EE.tail<3>().cross(W_r);
  const Eigen::Vector3d dx = p_g - W_p_h;
  const Eigen::Vector3d dv = v_g - W_v_h;
  if (!dx.allFinite() || !dv.allFinite()) {
    out.finite = false;
    return out;
  }
  out.stretch = dx.norm();
  out.released = out.stretch > config.release_stretch;

  // Spring-damper on the hand, clamped to the force the grip can pass
  Eigen::Vector3d f = config.stiffness * dx + config.damping * dv;
  const double f_norm = f.norm();
  if (f_norm > config.max_force) {
    f *= config.max_force / f_norm;
    out.saturated = true;
  }
  out.W_f_on_hand = f;
  // Reaction on the robot: force at the grasp point -> wrench at the TCP
  out.W_F_on_robot.head<3>() = -f;
  out.W_F_on_robot.tail<3>() = W_r.cross(-f);
  return out;
}

}  // namespace armscye
