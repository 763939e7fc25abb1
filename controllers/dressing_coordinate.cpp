#include "controllers/dressing_coordinate.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

DressingFrame makeDressingFrame(const ArmPosture& in_posture, const Eigen::Vector3d& v_hint,
                                const DressingCurveConfig& config) {
  DressingFrame f;
  f.posture = steadyBendPlane(in_posture, v_hint, config.plane_blend_sin);
  const ArmPosture& posture = f.posture;
  const double L_upper = upperArmLength(posture);
  const double L_fore = forearmLength(posture);
  f.e_fore = (posture.p_e - posture.p_h) / L_fore;
  f.e_upper = (posture.p_s - posture.p_e) / L_upper;
  f.psi = elbowAngle(posture);
  f.v = armPlaneNormal(posture, v_hint, config.straight_min_sin);

  // Fillet arc tangent to both axes; its tangent length r / tan(psi/2) is capped so the arc
  // fits on the shorter segment.
  const double half = 0.5 * f.psi;
  const double tan_half = std::tan(half);
  const double t_max = config.max_arc_fraction * std::min(L_upper, L_fore);
  const double t_d = std::min(config.arc_radius / tan_half, t_max);
  f.r = t_d * tan_half;  // == min(arc_radius, t_max tan(psi/2)); inf/inf never happens (psi<=pi)
  if (!std::isfinite(f.r)) {
    f.r = config.arc_radius;
  }
  f.arc_angle = kPi - f.psi;
  f.p_he = posture.p_e - t_d * f.e_fore;
  f.p_es = posture.p_e + t_d * f.e_upper;
  f.d1 = L_fore - t_d;
  f.d2 = L_upper - t_d;
  f.length = f.d1 + f.r * f.arc_angle + f.d2;

  // Arc centre on the inner bisector; a straight arm has no inner side, any in-plane normal
  // works since the arc then has zero length.
  Eigen::Vector3d b = f.e_upper - f.e_fore;
  if (b.norm() < 1e-9) {
    b = f.v.cross(f.e_upper);
  }
  // p_he - c is normal to the forearm (b's component along it is round-off)
  f.c = f.p_he + f.r * (b - b.dot(f.e_fore) * f.e_fore).normalized();
  if (!f.c.allFinite()) {
    f.c = posture.p_e;
  }
  return f;
}

namespace {

// Unit vector from the arc centre to p_he, the arc's omega = 0 direction.
Eigen::Vector3d arcStart(const DressingFrame& f) {
  Eigen::Vector3d a0 = f.p_he - f.c;
  const double n = a0.norm();
  return n > 0.0 ? Eigen::Vector3d(a0 / n) : Eigen::Vector3d(f.v.cross(f.e_fore));
}

}  // namespace

Eigen::Vector3d curvePoint(const DressingFrame& f, double s, Eigen::Vector3d* tangent,
                           CurveSegment* segment) {
  const double sigma = s * f.length;  // arc length from the hand [m]
  const double arc_len = f.r * f.arc_angle;
  if (sigma <= f.d1) {
    if (tangent)
      *tangent = f.e_fore;
    if (segment)
      *segment = CurveSegment::forearm;
    return f.posture.p_h + sigma * f.e_fore;
  }
  if (sigma >= f.d1 + arc_len) {
    if (tangent)
      *tangent = f.e_upper;
    if (segment)
      *segment = CurveSegment::upper_arm;
    return f.p_es + (sigma - f.d1 - arc_len) * f.e_upper;
  }
  const double omega = (sigma - f.d1) / f.r;
  const Eigen::Vector3d a0 = arcStart(f);
  if (tangent)
    *tangent = -std::sin(omega) * a0 + std::cos(omega) * f.e_fore;
  if (segment)
    *segment = CurveSegment::elbow;
  return f.c + f.r * (std::cos(omega) * a0 + std::sin(omega) * f.e_fore);
}

DressingCoordinate toDressingCoordinate(const DressingFrame& f, const Eigen::Vector3d& x,
                                        CurveSegment* segment) {
  const ArmPosture& p = f.posture;
  // (11) projection onto the arm plane, (12) distances along both segments
  const Eigen::Vector3d x_arm = x - f.v * f.v.dot(x - p.p_h);
  const double d_fore = (x_arm - p.p_h).dot(f.e_fore);
  const double d_upper = (x_arm - p.p_s).dot(-f.e_upper);

  CurveSegment seg;
  if (d_fore < f.d1 && d_upper > f.d2) {
    seg = CurveSegment::forearm;
  } else if (d_upper < f.d2 && d_fore > f.d1) {
    seg = CurveSegment::upper_arm;
  } else if (d_fore >= f.d1 && d_upper >= f.d2) {
    seg = CurveSegment::elbow;
  } else {
    // Inner wedge opposite the arc (small psi, deep inside the elbow): (12) says "elbow", but the
    // line through the arc centre meets the far side of the circle there; take the nearer axis.
    const Eigen::Vector3d off_fore = x_arm - (p.p_h + d_fore * f.e_fore);
    const Eigen::Vector3d off_upper = x_arm - (p.p_s - d_upper * f.e_upper);
    seg = off_fore.norm() <= off_upper.norm() ? CurveSegment::forearm : CurveSegment::upper_arm;
  }

  Eigen::Vector3d x_c;
  Eigen::Vector3d t;
  double sigma;  // arc length from the hand [m]
  switch (seg) {
    case CurveSegment::forearm:
      x_c = p.p_h + d_fore * f.e_fore;
      t = f.e_fore;
      sigma = d_fore;
      break;
    case CurveSegment::upper_arm:
      x_c = p.p_s - d_upper * f.e_upper;
      t = f.e_upper;
      sigma = f.length - d_upper;
      break;
    case CurveSegment::elbow:
    default: {
      // (13) foot point: where the line from the arc centre through x_arm meets the arc
      const Eigen::Vector3d a0 = arcStart(f);
      Eigen::Vector3d dir = x_arm - f.c;
      const double dn = dir.norm();
      double omega = 0.5 * f.arc_angle;
      if (dn > 1e-12) {
        dir /= dn;
        omega = std::atan2(dir.dot(f.e_fore), dir.dot(a0));
      }
      omega = std::clamp(omega, 0.0, f.arc_angle);
      x_c = f.c + f.r * (std::cos(omega) * a0 + std::sin(omega) * f.e_fore);
      t = -std::sin(omega) * a0 + std::cos(omega) * f.e_fore;
      sigma = f.d1 + omega * f.r;
      break;
    }
  }
  if (segment) {
    *segment = seg;
  }
  // (13), (14): distance, and the angle of x_c - x about the tangent measured from v
  const Eigen::Vector3d d = x_c - x;
  const Eigen::Vector3d w = t.cross(f.v);
  DressingCoordinate c;
  c.s = sigma / f.length;
  c.l = d.norm();
  c.theta = std::atan2(d.dot(w), d.dot(f.v));
  return c;
}

Eigen::Vector3d fromDressingCoordinate(const DressingFrame& f, const DressingCoordinate& c) {
  Eigen::Vector3d t;
  const Eigen::Vector3d x_c = curvePoint(f, c.s, &t);
  const Eigen::Vector3d w = t.cross(f.v);
  return x_c - c.l * (std::cos(c.theta) * f.v + std::sin(c.theta) * w);
}

ElbowArcProgress elbowArcProgress(const DressingFrame& frame) {
  if (!(frame.length > 0.0))
    return {0.5, 0.5};
  return {frame.d1 / frame.length, (frame.d1 + frame.r * frame.arc_angle) / frame.length};
}

}  // namespace armscye
