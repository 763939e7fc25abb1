// How much of the arm the sleeve covers, read from the cloth's geometry against the true arm
// (world frame), and how deep cloth nodes sink into the arm. Pure geometry, no physics, so it is
// unit-tested on hand-made rings.
//
// Coverage, after Wang, Sun, Erickson, Held, "One Policy to Dress Them All" (RSS 2023):
//   the opening   the armscye ring's plane: its centroid c and its Newell normal n (the area
//                 vector of the closed polygon, exact for a planar ring, a least-squares-like
//                 average for a draped one);
//   the crossing  where an arm segment's axis line meets that plane. It counts only when the
//                 opening encircles that segment there: the crossing lies inside the ring's
//                 polygon projected on the plane (|in-plane winding| >= 0.5) and the ring winds
//                 round the segment's axis (|winding| >= min_winding). The upper arm is tried
//                 first (a crossing at or above the elbow, or past the shoulder), then the
//                 forearm (clamped to the elbow and the hand), then an upper-arm crossing just
//                 below the elbow (the ring round the bend: at the elbow);
//   no crossing   the opening encircles neither segment (it has not reached the hand, slid off,
//                 or is folded flat): nothing is dressed: both ratios 0, the crossing at the
//                 hand.
// With L_u = |p_s - p_e|, L_f = |p_h - p_e| and d the crossing's distance from the elbow
// (+ towards the shoulder on the upper arm, - towards the hand on the forearm):
//   upper_arm_ratio  clamp(d / L_u, 0, 1): the dressed share of the upper arm (0 while the
//                    opening is on the forearm);
//   whole_arm_ratio  (L_f + clamp(d, -L_f, L_u)) / (L_f + L_u): the dressed share of the whole
//                    arm, measured from the hand (continuous through the elbow);
//   seam_gap_m       L_u - d: distance along the arm's axes from the crossing to the shoulder
//                    joint p_s (positive = short of the shoulder, negative = past it); L_u + L_f
//                    when nothing is dressed.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "controllers/arm_model.hpp"

namespace armscye {

/// Where the armscye opening sits on the arm (see the file comment).
struct SleeveCoverage {
  bool encircles = false;        ///< the opening encircles the upper arm or the forearm
  bool on_upper_arm = false;     ///< the crossing is on the upper arm (at or above the elbow)
  double from_elbow_m = 0.0;     ///< d: + towards the shoulder, - towards the hand [m]
  double upper_arm_ratio = 0.0;  ///< [0, 1]
  double whole_arm_ratio = 0.0;  ///< [0, 1]
  double seam_gap_m = 0.0;       ///< crossing to the shoulder along the axes [m]
  Eigen::Vector3d W_c_ring = Eigen::Vector3d::Zero();      ///< ring centroid [m]
  Eigen::Vector3d W_n_ring = Eigen::Vector3d::Zero();      ///< unit Newell normal (0 if degenerate)
  Eigen::Vector3d W_p_crossing = Eigen::Vector3d::Zero();  ///< the crossing [m]
};

/// Winding number of a closed polyline about the line through `origin` along unit `axis`.
double windingNumber(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis);

/// Coverage of the arm by the opening `ring` (indices into `nodes`). `scratch` holds the ring's
/// points between calls so a caller that keeps it does not allocate per sample.
SleeveCoverage sleeveCoverage(const ArmPosture& W_posture,
                              const std::vector<Eigen::Vector3d>& nodes,
                              const std::vector<int>& ring, double min_winding,
                              std::vector<Eigen::Vector3d>& scratch);
/// The same without a caller's scratch (tests, one-off calls).
SleeveCoverage sleeveCoverage(const ArmPosture& W_posture, const std::vector<Eigen::Vector3d>& loop,
                              double min_winding = 0.5);

/// Speed of a point from its positions window_s apart (a finite difference between samples
/// that far apart, the oldest available before the window has filled). Bullet's cloth jitters
/// by about 0.1 mm from one 10 ms sample to the next (10 mm/s between adjacent samples, on a
/// ring that does not move on the arm); over 0.25 s that noise is below 1 mm/s, so the speed
/// says whether the ring still moves along the arm. Storage is fixed at construction.
class WindowedSpeed {
 public:
  WindowedSpeed(double window_s, double sample_interval_s);
  /// Adds the position at time t [s] and returns the speed [m/s]; a second position at the
  /// same time (within 1e-9 s) is ignored and the last speed returned.
  double update(double t, const Eigen::Vector3d& p);
  double speed() const { return speed_; }

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  double window_s_;
  double speed_ = 0.0;
};

/// Depth [m] of point x inside the true arm: capsules round p_s-p_e and p_e-p_h, spheres at
/// the shoulder, the elbow and the hand (centre hand_offset beyond p_h along the forearm), the
/// radii of ArmRadii; a point is inside a part when its distance to the part's segment or centre
/// is below the radius. 0 outside every part.
double armPenetration(const ArmPosture& W_posture, const ArmRadii& radii, const Eigen::Vector3d& x);

/// Penetration depths of (sample, node) pairs with the node inside the arm, streamed into a
/// fixed histogram of 0.1 mm bins (the last bin holds everything deeper), so the 99th percentile
/// costs no allocation. The maximum is exact.
class PenetrationHistogram {
 public:
  static constexpr double kBin_m = 1e-4;
  static constexpr int kBins = 500;  ///< 0 .. 50 mm

  void add(double depth_m);
  double max_m() const { return max_m_; }
  long long count() const { return n_; }
  /// The q-quantile (0..1) of the depths added, as the upper edge of its bin (so within 0.1 mm
  /// above the exact value, never above the maximum); 0 when nothing was added.
  double quantile_m(double q) const;

 private:
  std::array<long long, kBins> bins_{};
  long long n_ = 0;
  double max_m_ = 0.0;
};

/// Penetration of every node into the arm at one instant: the deepest node [m] (0 if none is
/// inside); each inside node's depth goes into `histogram`.
double recordPenetration(const ArmPosture& W_posture, const ArmRadii& radii,
                         const std::vector<Eigen::Vector3d>& nodes,
                         PenetrationHistogram& histogram);

}  // namespace armscye
