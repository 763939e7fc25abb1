// What an episode produces: its outcome label, events, time series and metrics (the plain data
// that results.json and timeseries.csv serialise).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace armscye {

enum class Outcome {
  running,
  success,
  stuck_at_elbow,
  slip,
  collision,
  stopped_short,
  timeout,
  physics_failure
};
std::string outcomeName(Outcome outcome);

struct EpisodeEvent {
  double t = 0.0;      ///< [s]
  std::string type;    ///< dressing_start, elbow_passage, slip, lookahead_veto, ...
  std::string detail;  ///< human-readable
  double value = 0.0;  ///< the event's number in `unit` (the unit its detail uses), 0 if none
  std::string unit;    ///< "deg", "N", "mm", "s", "1" (a progress), "" when value is none
};

struct EpisodeSample {
  double t = 0.0;                ///< [s]
  double s_policy = 0.0;         ///< the policy's progress / phase [-]
  double s_ring = 0.0;           ///< ring-centroid progress [-]
  double s_ring_min = 0.0;       ///< least-advanced ring node [-]
  double s_ring_max = 0.0;       ///< most-advanced ring node [-]
  double winding = 0.0;          ///< ring winding number about the upper arm [-]
  double psi = 0.0;              ///< true elbow angle [rad]
  double psi_estimate = 0.0;     ///< estimated elbow angle [rad]
  double estimator_error = 0.0;  ///< |p_e_hat - p_e| [m]
  double pull = 0.0;             ///< filtered |pull| on the gripper [N]
  double force_on_arm = 0.0;     ///< low-passed |cloth-on-arm| estimate [N]
  double clearance = 0.0;        ///< gripper to the true arm [m]
  // Coverage of the true arm by the armscye opening (sleeve_coverage.hpp defines each).
  bool encircles = false;        ///< the opening encircles the upper arm or the forearm
  double upper_arm_ratio = 0.0;  ///< dressed share of the upper arm [0, 1]
  double whole_arm_ratio = 0.0;  ///< dressed share of the arm from the hand [0, 1]
  double seam_gap_m = 0.0;       ///< opening to the shoulder along the arm's axes [m]
  double from_elbow_m = 0.0;     ///< opening from the elbow: + up the upper arm, - the forearm
  double ring_speed_mps = 0.0;   ///< ring-centroid speed over ring_speed_window_s [m/s]
  Eigen::Vector3d W_c_ring = Eigen::Vector3d::Zero();  ///< ring centroid [m]
  double penetration_m = 0.0;  ///< deepest cloth node inside the body (arm proxies, torso) [m]
  int grasped_nodes = 0;
  int contact_nodes = 0;
  Eigen::Vector3d W_p_gripper = Eigen::Vector3d::Zero();  ///< D's TCP [m]
  Eigen::Vector3d W_p_target = Eigen::Vector3d::Zero();   ///< policy target [m]
  Eigen::Vector3d W_p_elbow_estimate = Eigen::Vector3d::Zero();
  Eigen::Vector3d W_p_elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d W_p_shoulder = Eigen::Vector3d::Zero();  ///< true shoulder joint [m]
  Eigen::Vector3d W_p_hand = Eigen::Vector3d::Zero();      ///< true hand [m]
  /// The cloth's pull on D's gripper at the sample, unfiltered, as a wrist F/T sensor reports
  /// it (`pull` is the slip monitor's low-passed magnitude) [N].
  Eigen::Vector3d W_f_pull = Eigen::Vector3d::Zero();
  /// The low-passed cloth-on-arm force (`force_on_arm` is its magnitude) [N].
  Eigen::Vector3d W_f_arm = Eigen::Vector3d::Zero();
  // What the person's arm bears (safety_metrics.hpp defines each).
  double wrist_force_N = 0.0;       ///< the soft hand's force on the person's hand [N]
  double shoulder_torque_Nm = 0.0;  ///< the coupling load's torque about the shoulder [N m]
  double elbow_torque_Nm = 0.0;     ///< the coupling load's torque about the elbow [N m]
};

/// The coverage at a fixed time after the policy converged (the gripper stops).
struct CoverageSnapshot {
  double t_s = -1.0;  ///< time of the sample [s]; -1: the episode ended before it
  bool encircles = false;
  double upper_arm_ratio = 0.0;
  double whole_arm_ratio = 0.0;
  double seam_gap_m = 0.0;
  double ring_speed_mps = 0.0;
  double winding = 0.0;
};
/// When the snapshots are taken: this long after the policy converged [s].
inline constexpr std::array<double, 4> kAfterConverged_s = {0.0, 1.0, 2.0, 4.0};

struct EpisodeMetrics {
  double progress_final = 0.0;      ///< ring centroid [-]
  double progress_min_final = 0.0;  ///< least-advanced ring node [-]
  double progress_max = 0.0;        ///< best ring-centroid progress reached [-]
  double winding_final = 0.0;
  double psi_initial_deg = 0.0;
  double psi_final_deg = 0.0;
  std::optional<double> psi_at_elbow_passage_deg;  ///< empty: no passage (JSON null)
  double estimator_error_max_m = 0.0;
  double estimator_error_avg_m = 0.0;
  double peak_pull_N = 0.0;
  double grasp_lag_max_m = 0.0;  ///< held nodes' largest distance from the gripper [m]
  double peak_force_on_arm_N = 0.0;
  double min_clearance_m = 0.0;
  double path_length_m = 0.0;  ///< executed gripper path
  double policy_progress_final = 0.0;
  // The coverage at the end (the label's numbers) and at fixed times after convergence.
  bool encircles_final = false;
  double upper_arm_ratio_final = 0.0;
  double whole_arm_ratio_final = 0.0;
  double seam_gap_final_m = 0.0;
  double ring_speed_final_mps = 0.0;
  std::array<CoverageSnapshot, kAfterConverged_s.size()> after_converged{};
  /// From convergence to the start of the quiet window that ended the episode at rest [s];
  /// Empty (JSON null): the label was not read at rest.
  std::optional<double> time_to_rest_s;
  /// From the dressing start to the policy's convergence: the time to dress [s]. Empty (JSON
  /// null): the policy never reached its goal.
  std::optional<double> time_to_converge_s;
  /// D's wait at the coordination gate before the elbow [s] (coordination.psi_open_deg); empty
  /// (JSON null): no gate, or D never reached it.
  std::optional<double> gate_wait_s;
  /// The label was read from a cloth still moving: the wait for rest hit settle_max_s or the
  /// time limit.
  bool not_at_rest = false;
  double penetration_max_m = 0.0;  ///< deepest node inside the body (arm, torso), any sample [m]
  double penetration_p99_m = 0.0;  ///< 99th percentile over (sample, node inside) pairs [m]
  /// Gripper at the end to its path's end: the target it converged to, on the final estimate [m];
  /// Empty (JSON null): the policy never converged. The impedance leaves about pull / stiffness.
  std::optional<double> gripper_path_end_gap_m;
  /// How far the path's end moved while dressing: the converged target to the end of the plan
  /// made on the initial estimate [m] (a compliant arm stretched to a new posture, the estimate
  /// corrected); empty (JSON null): the policy never converged.
  std::optional<double> path_end_shift_m;
  // Safety (safety_metrics.hpp): peaks over the samples, and the time above each threshold of
  // the scenario's `safety` section (SafetyThresholds) [s].
  double pull_time_above_s = 0.0;  ///< the pull (peak: peak_pull_N) above safety.pull_N
  double peak_wrist_force_N = 0.0;
  double wrist_force_time_above_s = 0.0;
  double peak_shoulder_torque_Nm = 0.0;
  double shoulder_torque_time_above_s = 0.0;
  double peak_elbow_torque_Nm = 0.0;
  double elbow_torque_time_above_s = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  long long cloth_steps = 0;
};

struct EpisodeResult {
  Outcome outcome = Outcome::running;
  std::string detail;  ///< why the label was given
  std::vector<EpisodeEvent> events;
  std::vector<EpisodeSample> samples;
  std::vector<Eigen::Vector3d> W_planned;  ///< the policy's full plan on the initial estimate
  EpisodeMetrics metrics;
  std::uint64_t state_hash = 0;  ///< DressingScene::stateHash at the end
};

}  // namespace armscye
