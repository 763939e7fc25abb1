#include "engine/sim/synthetic_stretch.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>

namespace armscye {
namespace {

// Potential energy of the arm's weight; COMs at de Leva's fractions of each segment.
double potential(const ArmModel& m, const SyntheticStretchConfig& cfg, const ArmAngles& q) {
  const ArmPosture p = forwardKinematics(m, q);
  const Eigen::Vector3d c_upper = p.p_s + 0.577 * (p.p_e - p.p_s);
  const Eigen::Vector3d c_fore = p.p_e + 0.457 * (p.p_h - p.p_e);
  return -cfg.gravity.dot(cfg.segment_mass[0] * c_upper + cfg.segment_mass[1] * c_fore +
                          cfg.segment_mass[2] * p.p_h);
}

// tau_g = -dV/dq by central differences (smooth, only used offline)
Eigen::Vector4d gravityTorque(const ArmModel& m, const SyntheticStretchConfig& cfg,
                              const ArmAngles& q) {
  Eigen::Vector4d tau;
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    ArmAngles a = q, b = q;
    a[j] += h;
    b[j] -= h;
    tau[j] = -(potential(m, cfg, a) - potential(m, cfg, b)) / (2.0 * h);
  }
  return tau;
}

}  // namespace

SyntheticStretch synthesizeStretch(const ArmPosture& start, const SyntheticStretchConfig& cfg) {
  const ArmModel model = makeArmModel(start);
  const ArmAngles q_start = inverseKinematics(model, start);
  const Eigen::Matrix4d K = cfg.joint_stiffness.asDiagonal();
  const double sag = 1.0 - cfg.support;
  // rest posture such that the unpulled arm is in equilibrium at the start
  const ArmAngles q_rest = q_start - K.inverse() * (sag * gravityTorque(model, cfg, q_start));
  std::mt19937_64 rng(cfg.seed);
  std::normal_distribution<double> noise(0.0, cfg.tremor / std::sqrt(cfg.rate));

  SyntheticStretch out;
  ArmAngles q = q_start;
  Eigen::Vector3d tremor = Eigen::Vector3d::Zero();
  const int n = static_cast<int>(std::lround(cfg.duration * cfg.rate));
  for (int i = 0; i <= n; ++i) {
    const double t = i / cfg.rate;
    // smooth force ramp along the current shoulder->hand direction (the optimal stretch)
    const double ramp = 0.5 - 0.5 * std::cos(M_PI * std::min(1.0, t / cfg.duration));
    const ArmPosture p0 = forwardKinematics(model, q);
    const Eigen::Vector3d dir = (p0.p_h - p0.p_s).normalized();
    tremor += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d F = cfg.force_max * ramp * dir + tremor;
    // Newton on r(q) = K (q - q_rest) - J(q)^T F, with the Gauss-Newton part of the Hessian
    for (int it = 0; it < 20; ++it) {
      const HandJacobian J = handJacobian(model, q);
      const Eigen::Vector4d r =
          K * (q - q_rest) - J.transpose() * F - sag * gravityTorque(model, cfg, q);
      if (r.norm() < 1e-10) {
        break;
      }
      const Eigen::Matrix4d H = K + 1e-3 * J.transpose() * J;
      ArmAngles dq = -H.ldlt().solve(r);
      const double m = dq.cwiseAbs().maxCoeff();
      if (m > 0.05) {
        dq *= 0.05 / m;
      }
      q += dq;
      q[2] = std::max(q[2], 0.0);  // no hyperextension of the elbow
    }
    out.t.push_back(t);
    out.angles.push_back(q);
    out.postures.push_back(forwardKinematics(model, q));
  }
  return out;
}

}  // namespace armscye
