// Safety metrics of an episode: what the dressing puts on the person, each as its peak and as the
// time it spends above a threshold from the physical-HRI literature (docs/episodes.md, "Safety
// metrics", gives each source):
//   pull            the cloth's pull on D's gripper (EpisodeSample::pull, low-passed) [N];
//   wrist force     the soft hand's force on the person's hand, |W_f_on_hand| of the tick's
//                   spring-damper coupling (soft_hand.hpp) [N];
//   shoulder torque |(tau_alpha, tau_beta)| of the arm's external joint torque tau_ext
//                   (human_arm.hpp: J_h^T f_hand plus the cloth's point forces where the scene
//                   applies them), the load the person's shoulder muscles balance in the arm's
//                   equation of motion; the two shoulder axes are orthogonal, so this is the
//                   load moment about the shoulder joint projected on the plane of its two
//                   axes [N m];
//   elbow torque    |(tau_phi, tau_gamma)|, the same at the elbow (orthogonal axes too) [N m].
// Gravity and the arm's own inertia are not loads from the dressing and are not in tau_ext.
// Pure functions and a small accumulator, unit-tested on synthetic samples.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace armscye {

/// The thresholds of the safety metrics (scenario section `safety`).
struct SafetyThresholds {
  /// The pull: the 10 N stop of a sleeve-pulling dressing test rig (Kapusta et al., RO-MAN
  /// 2016) [N].
  double pull_N = 10.0;
  /// The wrist force: ISO/TS 15066:2016 Table A.2, body region "hands and fingers", the largest
  /// permissible quasi-static contact force (140 N; 280 N transient) [N].
  double wrist_force_N = 140.0;
  /// The shoulder: 15 % of a small adult's largest voluntary shoulder-flexion moment (about 45 N m,
  /// women's mean), a load that can be held for long (occupational shoulder loads of 10-20 %
  /// of it, Mathiassen and Ahsberg 1999; Rohmert 1960) [N m].
  double shoulder_torque_Nm = 6.75;
  /// The elbow: 15 % of a small adult's largest voluntary elbow-flexion moment (about 30 N m:
  /// half of young men's, 0.78 N m/kg concentric, Lategan and Kruger 2003) [N m].
  double elbow_torque_Nm = 4.5;
};

/// The peak of a sampled magnitude and the time it spends above a threshold. Each sample stands
/// for the interval since the previous one (the first for none), so the time above is the sum
/// of t_k - t_{k-1} over the samples strictly above the threshold; a sample at the previous
/// one's instant (or earlier) adds nothing.
class PeakAndTimeAbove {
 public:
  explicit PeakAndTimeAbove(double threshold = HUGE_VAL) : threshold_(threshold) {}
  void add(double t_s, double value);
  double peak() const { return peak_; }                 ///< 0 before any sample
  double timeAbove_s() const { return time_above_s_; }  ///< [s]
  double threshold() const { return threshold_; }

 private:
  double threshold_;
  double peak_ = 0.0;
  double time_above_s_ = 0.0;
  double t_prev_ = 0.0;
  bool have_prev_ = false;
};

/// |(tau_alpha, tau_beta)| of a joint torque of the arm's chart q = [alpha beta phi gamma] [N m].
double shoulderTorqueNm(const Eigen::Vector4d& tau);
/// |(tau_phi, tau_gamma)| [N m].
double elbowTorqueNm(const Eigen::Vector4d& tau);

}  // namespace armscye
