// What an episode produces: its outcome label, events, time series and metrics (the plain data
// that results.json and timeseries.csv serialise).
#pragma once

#include <cstdint>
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
  double value = 0.0;  ///< the event's number (force, distance, ...), 0 if none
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
  int grasped_nodes = 0;
  int contact_nodes = 0;
  Eigen::Vector3d W_p_gripper = Eigen::Vector3d::Zero();  ///< D's TCP [m]
  Eigen::Vector3d W_p_target = Eigen::Vector3d::Zero();   ///< policy target [m]
  Eigen::Vector3d W_p_elbow_estimate = Eigen::Vector3d::Zero();
  Eigen::Vector3d W_p_elbow = Eigen::Vector3d::Zero();
};

struct EpisodeMetrics {
  double progress_final = 0.0;      ///< ring centroid [-]
  double progress_min_final = 0.0;  ///< least-advanced ring node [-]
  double progress_max = 0.0;        ///< best ring-centroid progress reached [-]
  double winding_final = 0.0;
  double psi_initial_deg = 0.0;
  double psi_final_deg = 0.0;
  double psi_at_elbow_passage_deg = -1.0;  ///< -1: no passage
  double estimator_error_max_m = 0.0;
  double estimator_error_avg_m = 0.0;
  double peak_pull_N = 0.0;
  double peak_force_on_arm_N = 0.0;
  double min_clearance_m = 0.0;
  double path_length_m = 0.0;  ///< executed gripper path
  double policy_progress_final = 0.0;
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
