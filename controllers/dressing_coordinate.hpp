// The dressing coordinate (s, l, theta) of controllers/README.md §5, eqs. (11)-(14), and the
// progress dynamics (20).
//
// Progress curve. In the arm plane (normal v) the curve runs from the hand p_h along the forearm
// axis to p_he, round an elbow arc to p_es, and up the upper-arm axis to the shoulder p_s. The
// arc is a fillet of radius r tangent to both axes: its centre c lies on the inner bisector of
// the elbow at |c - p_e| = r / sin(psi/2), and p_he, p_es lie r / tan(psi/2) from the elbow.
// Points of the elbow region map to the curve along the line from c, so near the elbow
// (s, l, theta) are the coordinates of a horn torus (tube radius r = distance from the tube
// centre circle to the torus centre c), joining the two cylinder coordinates smoothly.
// r = min(arc_radius, max_arc_fraction * min(|d_fore|, |d_upper|) * tan(psi/2)), so the arc
// always fits on both segments; at psi = pi the arc has zero length and the curve is a line.
//
// Coordinates of a point x.
//   s      arc-length fraction of its curve point x_c (0 at the hand, 1 at the shoulder; the
//          straight segments extend beyond both ends, giving s < 0 past the hand, s > 1 past
//          the shoulder: the upper-arm axis continued through the joint, under the top of the
//          shoulder, which a path over the shoulder follows; controllers/README.md §5).
//   l      |x - x_c| [m].
//   theta  signed angle of (x_c - x) about the curve tangent t, measured from v:
//          theta = atan2((x_c - x) . (t x v), (x_c - x) . v)  in (-pi, pi].
//          v is oriented by the caller's hint, which should point towards the body; then
//          theta = 0 is a point on the far side of the arm from the body, and a path that stays
//          above/outside the arm never crosses the wrap at +-pi (the body side).
#pragma once

#include <Eigen/Core>

#include "controllers/arm_model.hpp"

namespace armscye {

struct DressingCurveConfig {
  double arc_radius = 0.06;        ///< nominal elbow-arc radius r [m]
  double max_arc_fraction = 0.5;   ///< arc tangent length <= this * shorter segment length
  double straight_min_sin = 1e-6;  ///< below this sine of the bend the arm counts as straight
  /// Below this sine of the bend the plane is steadied (steadyBendPlane); 0 = never.
  double plane_blend_sin = kDefaultPlaneBlendSin;
};

/// The progress curve of one posture, precomputed once per tick (allocation free).
struct DressingFrame {
  ArmPosture posture;
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ();        ///< unit arm-plane normal (towards the body)
  Eigen::Vector3d e_fore = Eigen::Vector3d::UnitX();   ///< unit p_h -> p_e
  Eigen::Vector3d e_upper = Eigen::Vector3d::UnitX();  ///< unit p_e -> p_s
  Eigen::Vector3d c = Eigen::Vector3d::Zero();         ///< arc centre (torus centre) [m]
  Eigen::Vector3d p_he = Eigen::Vector3d::Zero();      ///< forearm -> arc transition [m]
  Eigen::Vector3d p_es = Eigen::Vector3d::Zero();      ///< arc -> upper-arm transition [m]
  double psi = 0.0;                                    ///< elbow angle [rad]
  double r = 0.0;                                      ///< arc radius used [m]
  double arc_angle = 0.0;                              ///< pi - psi [rad]
  double d1 = 0.0;                                     ///< |p_h p_he| [m]
  double d2 = 0.0;                                     ///< |p_s p_es| [m]
  double length = 0.0;                                 ///< |d_curve| = d1 + r * arc_angle + d2 [m]
};

/// Where the elbow arc lies on the progress curve: s at its two ends [-].
struct ElbowArcProgress {
  double s_begin = 0.0;  ///< forearm -> arc (p_he)
  double s_end = 0.0;    ///< arc -> upper arm (p_es)
  double middle() const { return 0.5 * (s_begin + s_end); }
};

/// s of the arc's ends on `frame`'s progress curve; a zero-length curve gives 0.5 for both.
ElbowArcProgress elbowArcProgress(const DressingFrame& frame);

struct DressingCoordinate {
  double s = 0.0;      ///< progress [-]
  double l = 0.0;      ///< distance to the progress curve [m]
  double theta = 0.0;  ///< angle about the curve [rad]
};

enum class CurveSegment { forearm, elbow, upper_arm };

/// Builds the progress curve of `posture`; `v_hint` orients the plane normal (towards the body)
/// and replaces it when the arm is straight. Near a straight arm the posture is first steadied
/// by steadyBendPlane (config.plane_blend_sin); frame.posture is the posture actually used.
DressingFrame makeDressingFrame(const ArmPosture& posture, const Eigen::Vector3d& v_hint,
                                const DressingCurveConfig& config = {});

/// Point on the progress curve at progress s, with its unit tangent (direction of growing s).
Eigen::Vector3d curvePoint(const DressingFrame& frame, double s, Eigen::Vector3d* tangent = nullptr,
                           CurveSegment* segment = nullptr);

/// x -> (s, l, theta), eqs. (11)-(14). `segment` reports the region chosen by (12).
DressingCoordinate toDressingCoordinate(const DressingFrame& frame, const Eigen::Vector3d& x,
                                        CurveSegment* segment = nullptr);

/// (s, l, theta) -> x, the exact inverse of toDressingCoordinate on the regions of (12).
Eigen::Vector3d fromDressingCoordinate(const DressingFrame& frame, const DressingCoordinate& c);

/// Progress dynamics (20): s_{T+1} = s_T + min(c, s_target - s_T), with c > 0.
inline double progressStep(double s, double s_target, double c) {
  const double ds = s_target - s;
  return s + (ds < c ? ds : c);
}

}  // namespace armscye
