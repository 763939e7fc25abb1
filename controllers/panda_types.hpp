// Fixed-size Eigen types and published constants of the Franka Panda, shared by the controllers
// and the engine's robot model so both speak of one ready posture and one set of limits.
#pragma once

#include <Eigen/Core>

namespace armscye {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, 7, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;
using Jacobian6x7 = Eigen::Matrix<double, 6, 7>;

/// Panda joint torque limits [Nm] (franka datasheet).
inline Vector7d pandaTorqueLimits() {
  return (Vector7d() << 87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0).finished();
}

/// Panda "ready" posture [rad]: TCP at (0.3069, 0, 0.4869) m in the base frame, pointing down.
inline Vector7d pandaReadyPosture() {
  constexpr double kPi = 3.14159265358979323846;
  return (Vector7d() << 0.0, -kPi / 4, 0.0, -3 * kPi / 4, 0.0, kPi / 2, kPi / 4).finished();
}

}  // namespace armscye
