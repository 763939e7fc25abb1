#include "controllers/arm_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace armscye {
namespace {

Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d rotY(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// Any unit vector normal to `a` (unit), close to `hint` when possible.
Eigen::Vector3d normalTo(const Eigen::Vector3d& a, const Eigen::Vector3d& hint) {
  Eigen::Vector3d n = hint - hint.dot(a) * a;
  if (n.norm() < 1e-9) {
    // hint parallel to a: take the coordinate axis least aligned with a
    Eigen::Index i = 0;
    a.cwiseAbs().minCoeff(&i);
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
    n = e - e.dot(a) * a;
  }
  return n.normalized();
}

struct Frames {
  Eigen::Matrix3d R_u;  // upper-arm frame, column 0 = u
  Eigen::Matrix3d R_f;  // forearm frame, column 0 = f
};

Frames frames(const ArmModel& m, const ArmAngles& q) {
  Frames fr;
  fr.R_u = m.R_ref * rotZ(q[0]) * rotY(-q[1]);
  fr.R_f = fr.R_u * rotZ(q[2]) * rotY(-q[3]);
  return fr;
}

}  // namespace

ArmModel makeArmModel(const ArmPosture& initial, const Eigen::Vector3d& normal_hint) {
  if (!initial.p_s.allFinite() || !initial.p_e.allFinite() || !initial.p_h.allFinite()) {
    throw std::invalid_argument("makeArmModel: posture has a non-finite coordinate");
  }
  ArmModel m;
  m.l_upper = upperArmLength(initial);
  m.l_fore = forearmLength(initial);
  if (m.l_upper < 1e-6 || m.l_fore < 1e-6) {
    throw std::invalid_argument(
        "makeArmModel: zero-length arm segment (shoulder, elbow and hand "
        "must be distinct points)");
  }
  m.p_s = initial.p_s;
  const Eigen::Vector3d x = (initial.p_e - initial.p_s).normalized();
  // z_ref = u x f (the flexion axis); a nearly straight arm has no plane, so take the hint
  Eigen::Vector3d z = x.cross((initial.p_h - initial.p_e).normalized());
  z = z.norm() > 1e-3 ? Eigen::Vector3d(z.normalized()) : normalTo(x, normal_hint);
  m.R_ref.col(0) = x;
  m.R_ref.col(1) = z.cross(x);
  m.R_ref.col(2) = z;
  return m;
}

ArmPosture forwardKinematics(const ArmModel& m, const ArmAngles& q) {
  const Frames fr = frames(m, q);
  ArmPosture p;
  p.p_s = m.p_s;
  p.p_e = m.p_s + m.l_upper * fr.R_u.col(0);
  p.p_h = p.p_e + m.l_fore * fr.R_f.col(0);
  return p;
}

Eigen::Vector3d handPosition(const ArmModel& m, const ArmAngles& q) {
  return forwardKinematics(m, q).p_h;
}

HandJacobian handJacobian(const ArmModel& m, const ArmAngles& q) {
  // Each angle rotates everything distal to it about a world axis w; d p_h = w x (p_h - pivot).
  const Frames fr = frames(m, q);
  const Eigen::Vector3d u = fr.R_u.col(0);
  const Eigen::Vector3d f = fr.R_f.col(0);
  const Eigen::Vector3d sh = m.l_upper * u + m.l_fore * f;  // p_h - p_s
  const Eigen::Vector3d eh = m.l_fore * f;                  // p_h - p_e
  const Eigen::Vector3d w_alpha = m.R_ref.col(2);
  const Eigen::Vector3d w_beta = -(m.R_ref * rotZ(q[0])).col(1);
  const Eigen::Vector3d w_phi = fr.R_u.col(2);
  const Eigen::Vector3d w_gamma = -(fr.R_u * rotZ(q[2])).col(1);
  HandJacobian J;
  J.col(0) = w_alpha.cross(sh);
  J.col(1) = w_beta.cross(sh);
  J.col(2) = w_phi.cross(eh);
  J.col(3) = w_gamma.cross(eh);
  return J;
}

ArmAngles inverseKinematics(const ArmModel& m, const ArmPosture& posture) {
  const Eigen::Vector3d u = m.R_ref.transpose() * (posture.p_e - posture.p_s).normalized();
  ArmAngles q;
  q[1] = std::asin(std::clamp(u.z(), -1.0, 1.0));
  q[0] = std::atan2(u.y(), u.x());
  const Eigen::Matrix3d R_u = m.R_ref * rotZ(q[0]) * rotY(-q[1]);
  const Eigen::Vector3d f = R_u.transpose() * (posture.p_h - posture.p_e).normalized();
  q[3] = std::asin(std::clamp(f.z(), -1.0, 1.0));
  q[2] = std::atan2(f.y(), f.x());
  return q;
}

double elbowAngle(const ArmPosture& p) {
  const Eigen::Vector3d a = p.p_s - p.p_e;
  const Eigen::Vector3d b = p.p_h - p.p_e;
  // atan2 of |a x b| and a.b stays accurate near 0 and pi where acos loses digits
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

ArmPosture transformPosture(const Eigen::Isometry3d& T, const ArmPosture& p) {
  ArmPosture out;
  out.p_s = T * p.p_s;
  out.p_e = T * p.p_e;
  out.p_h = T * p.p_h;
  return out;
}

double elbowAngle(const ArmAngles& q) {
  // psi = pi - bend, and the bend direction f has cos(bend) = cos(phi) cos(gamma)
  const double c = std::cos(q[2]) * std::cos(q[3]);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  return std::atan2(s, -c);
}

double upperArmLength(const ArmPosture& p) {
  return (p.p_e - p.p_s).norm();
}
double forearmLength(const ArmPosture& p) {
  return (p.p_h - p.p_e).norm();
}

ArmPosture steadyBendPlane(const ArmPosture& p, const Eigen::Vector3d& hint, double blend_sin) {
  if (!(blend_sin > 0.0)) {
    return p;
  }
  const Eigen::Vector3d n = (p.p_e - p.p_s).normalized().cross((p.p_h - p.p_e).normalized());
  const double sin_bend = n.norm();
  if (!(sin_bend < blend_sin) || !(sin_bend > 0.0)) {
    return p;  // bent enough (or exactly straight: no elbow offset to rotate)
  }
  const Eigen::Vector3d a = (p.p_h - p.p_s).normalized();
  Eigen::Vector3d n_meas = n / sin_bend;
  if (n_meas.dot(hint) < 0.0) {
    n_meas = -n_meas;
  }
  const Eigen::Vector3d n_hint = normalTo(a, hint);
  const double x = sin_bend / blend_sin;
  const double w = x * x * (3.0 - 2.0 * x);
  const Eigen::Vector3d blend = w * n_meas + (1.0 - w) * n_hint;
  if (blend.norm() < 1e-9) {
    return p;
  }
  const Eigen::Vector3d n_goal = blend.normalized();
  const double angle = std::atan2(a.dot(n_meas.cross(n_goal)), n_meas.dot(n_goal));
  ArmPosture out = p;
  out.p_e = p.p_s + Eigen::AngleAxisd(angle, a) * (p.p_e - p.p_s);
  return out;
}

Eigen::Vector3d armPlaneNormal(const ArmPosture& p, const Eigen::Vector3d& hint, double min_sin) {
  const Eigen::Vector3d u = (p.p_e - p.p_s).normalized();
  const Eigen::Vector3d f = (p.p_h - p.p_e).normalized();
  Eigen::Vector3d n = u.cross(f);
  if (n.norm() <= min_sin) {
    const Eigen::Vector3d axis = (p.p_h - p.p_s).normalized();
    return normalTo(axis, hint);
  }
  n.normalize();
  return n.dot(hint) < 0.0 ? Eigen::Vector3d(-n) : n;
}

}  // namespace armscye
