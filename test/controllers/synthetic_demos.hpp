// Synthetic dressing demonstrations with a known ground truth, shared by the policy tests and
// the GMM benchmark: the gripper follows l = l_truth(s), theta = theta0 + dtheta_truth(s, psi)
// along the progress curve of a planar arm with elbow angle psi (body towards +z).
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "controllers/dressing_coordinate.hpp"
#include "controllers/dressing_policy.hpp"

namespace armscye::testing {

inline ArmPosture planarPosture(double psi, const Eigen::Vector3d& p_s = Eigen::Vector3d::Zero()) {
  ArmPosture p;
  p.p_s = p_s;
  p.p_e = p_s + 0.253 * Eigen::Vector3d::UnitX();
  const double a = M_PI - psi;  // forearm turns by pi - psi from the upper-arm direction
  p.p_h = p.p_e + 0.264 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  return p;
}

inline double lTruth(double s) {
  return 0.10 + 0.03 * std::sin(M_PI * s);
}
inline double dthetaTruth(double s, double psi) {
  return 0.4 * s * (psi - M_PI / 2);
}
inline double dzTruth(double s) {
  return 0.5 * s;
}
inline constexpr double kTheta0 = 0.3;

/// `s_end` > 1 carries the path past the shoulder joint (controllers/README.md §5).
inline Demonstration syntheticDemo(double psi, int n = 200, double duration = 5.0,
                                   double s_end = 1.0) {
  Demonstration d;
  d.name = "psi" + std::to_string(static_cast<int>(std::lround(psi * 180.0 / M_PI)));
  d.posture = planarPosture(psi);
  const DressingFrame f = makeDressingFrame(d.posture, Eigen::Vector3d::UnitZ());
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  for (int i = 0; i < n; ++i) {
    const double s = s_end * static_cast<double>(i) / (n - 1);
    d.t.push_back(duration * s / s_end);
    d.x.push_back(fromDressingCoordinate(f, {s, lTruth(s), kTheta0 + dthetaTruth(s, psi)}));
    d.q.push_back(q0 * Eigen::Quaterniond(Eigen::AngleAxisd(dzTruth(s), Eigen::Vector3d::UnitZ())));
  }
  return d;
}

inline std::vector<Demonstration> syntheticDemos(int n = 200) {
  std::vector<Demonstration> demos;
  for (double deg : {90.0, 110.0, 130.0, 150.0})
    demos.push_back(syntheticDemo(deg * M_PI / 180.0, n));
  return demos;
}

}  // namespace armscye::testing
