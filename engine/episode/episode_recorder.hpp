// The episode's recorder: every sample_interval_s it measures the scene against the ground
// truth (world frame) and keeps the time series and the running metrics:
//   ring progress  s of the armscye ring's centroid on the true posture's progress curve, and
//                  of its least- and most-advanced nodes;
//   winding        the ring's winding number about the upper-arm axis (the signed angle swept
//                  by the ring's nodes projected on the plane normal to p_e -> p_s, over 2 pi);
//   estimator      |p_e_hat - p_e|; psi true and estimated;
//   forces         the grasp's filtered pull and its unfiltered vector (what a wrist F/T
//                  sensor reads), the low-passed cloth-on-arm estimate as a vector;
//   skeleton       the true shoulder, elbow and hand, the estimated elbow;
//   clearance      FCL signed distance from the gripper to the true arm;
//   coverage       where the armscye opening sits on the true arm (upper-arm and whole-arm
//                  ratios, the seam's gap to the shoulder: sleeve_coverage.hpp), the ring
//                  centroid's speed since the previous sample, and every cloth node's depth
//                  inside the body the cloth touches (ClothWorld::nodePenetrations: the arm
//                  proxies on the true posture and the torso, whose radii are the cloth's, 5 mm
//                  more than FCL's arm) (the worst per sample; the episode's worst and 99th
//                  percentile in the metrics); after markConverged the coverage at the fixed
//                  times kAfterConverged_s;
//   safety         the soft hand's force on the person's hand and the coupling load's torque
//                  about the shoulder and the elbow (safety_metrics.hpp), each with its peak and
//                  its time above the scenario's threshold, and the pull's time above its own.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "controllers/dressing_coordinate.hpp"
#include "engine/episode/episode_result.hpp"
#include "engine/episode/safety_metrics.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/episode/sleeve_coverage.hpp"
#include "engine/sim/collision.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace armscye {

/// Progress, least progress and winding of a ring of points around a posture (world frame).
struct RingProgress {
  double s_centroid = 0.0;
  double s_min = 0.0;
  double s_max = 0.0;
  double winding = 0.0;
};
RingProgress ringProgress(const DressingFrame& frame, const std::vector<Eigen::Vector3d>& nodes,
                          const std::vector<int>& ring);

/// The progress curve the episode measures against: the posture's, with v up in the world (the
/// shipped policies use v_hint = +z of D's base, and robot bases are only yawed).
DressingFrame worldDressingFrame(const ArmPosture& W_posture);

/// What the controllers knew at the sample (world frame).
struct ControlSnapshot {
  double s_policy = 0.0;                                 ///< policy progress; 0 before the start
  double psi_estimate = 0.0;                             ///< [rad]
  ArmPosture W_estimate;                                 ///< estimated posture [m]
  Eigen::Vector3d W_p_target = Eigen::Vector3d::Zero();  ///< D's target [m]
  Eigen::Vector3d W_f_arm = Eigen::Vector3d::Zero();     ///< low-passed cloth-on-arm force [N]
};

class EpisodeRecorder {
 public:
  explicit EpisodeRecorder(const Scenario& scenario);

  /// True when a sample is due at time t [s].
  bool due(double t) const;
  /// Measures the scene now, appends the sample to `result` and updates its metrics.
  const EpisodeSample& record(const DressingScene& scene, const ControlSnapshot& control,
                              EpisodeResult& result);
  /// The policy converged at time t [s]: the coverage snapshots count from here.
  void markConverged(double t);
  /// The metrics read from the last sample at the end of the episode.
  void finish(const DressingScene& scene, EpisodeResult& result) const;
  /// The true posture's dressing frame of the last sample.
  const DressingFrame& frame() const { return frame_; }

 private:
  /// Measures the safety magnitudes into the sample just appended, adds them to the peaks and
  /// times above, copies those into the metrics; returns the sample.
  EpisodeSample& recordSafety(const DressingScene& scene, EpisodeSample& s, EpisodeMetrics& m);
  // The cloth's part of a sample: the ring's progress and coverage, the penetration.
  void recordCloth(const ClothWorld& cloth, const ArmPosture& P, const EpisodeResult& result,
                   EpisodeSample& s);

  ArmRadii radii_;
  double interval_s_ = 0.01;
  std::vector<Primitive> gripper_;
  double t_last_ = -1.0;
  DressingFrame frame_;
  double error_sum_ = 0.0;
  long long error_n_ = 0;
  Eigen::Vector3d W_p_gripper_prev_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
  double min_winding_ = 0.5;
  std::vector<Eigen::Vector3d> ring_scratch_;
  WindowedSpeed ring_speed_;
  double t_converged_ = -1.0;  ///< -1: not yet
  PenetrationHistogram penetration_;
  std::vector<double> depths_;  // per node, this sample [m]
  PeakAndTimeAbove pull_, wrist_, shoulder_, elbow_;
};

}  // namespace armscye
