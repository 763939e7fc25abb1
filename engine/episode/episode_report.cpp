#include "engine/episode/episode_report.hpp"

#include <cstdio>
#include <filesystem>

#include "engine/episode/episode_summary.hpp"
#include "engine/episode/scenario_keys.hpp"
#include "engine/io/csv_table.hpp"

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

nlohmann::json episodeResultsJson(const Scenario& sc, const EpisodeResult& r) {
  nlohmann::json j;
  j["format_version"] = kResultsFormatVersion;
  j["label"] = outcomeName(r.outcome);
  j["detail"] = r.detail;
  nlohmann::json events = nlohmann::json::array();
  for (const EpisodeEvent& e : r.events)
    events.push_back({{"t_s", e.t},
                      {"type", e.type},
                      {"detail", e.detail},
                      {"value", e.value},
                      {"unit", e.unit}});
  j["events"] = events;
  const EpisodeMetrics& m = r.metrics;
  j["metrics"] = episodeMetricsJson(m);
  j["wall_time_s"] = m.wall_time_s;
  j["state_hash"] = stateHashText(r.state_hash);
  // The settings as the key table describes them (a scenario file that reproduces the
  // episode) and the one derived number a reader needs: the grasp's slip limit.
  const GraspConfig& g = sc.scene.grasp;
  j["scenario"] = {{"source", sc.source},
                   {"keys", scenarioKeysJson(sc)},
                   {"grasp_limit_N", 2.0 * g.grip_force * g.mu}};
  return j;
}

const std::array<TimeSeriesColumn, 51>& timeSeriesColumns() {
  static const std::array<TimeSeriesColumn, 51> columns = {{
      {"t_s", [](const EpisodeSample& s) { return s.t; }},
      {"s_policy", [](const EpisodeSample& s) { return s.s_policy; }},
      {"s_ring", [](const EpisodeSample& s) { return s.s_ring; }},
      {"s_ring_min", [](const EpisodeSample& s) { return s.s_ring_min; }},
      {"s_ring_max", [](const EpisodeSample& s) { return s.s_ring_max; }},
      {"winding", [](const EpisodeSample& s) { return s.winding; }},
      {"psi_deg", [](const EpisodeSample& s) { return s.psi / kDeg; }},
      {"psi_est_deg", [](const EpisodeSample& s) { return s.psi_estimate / kDeg; }},
      {"est_error_m", [](const EpisodeSample& s) { return s.estimator_error; }},
      {"pull_N", [](const EpisodeSample& s) { return s.pull; }},
      {"force_on_arm_N", [](const EpisodeSample& s) { return s.force_on_arm; }},
      {"clearance_m", [](const EpisodeSample& s) { return s.clearance; }},
      {"grasped_nodes",
       [](const EpisodeSample& s) { return static_cast<double>(s.grasped_nodes); }},
      {"contact_nodes",
       [](const EpisodeSample& s) { return static_cast<double>(s.contact_nodes); }},
      {"gripper_x_m", [](const EpisodeSample& s) { return s.W_p_gripper.x(); }},
      {"gripper_y_m", [](const EpisodeSample& s) { return s.W_p_gripper.y(); }},
      {"gripper_z_m", [](const EpisodeSample& s) { return s.W_p_gripper.z(); }},
      {"target_x_m", [](const EpisodeSample& s) { return s.W_p_target.x(); }},
      {"target_y_m", [](const EpisodeSample& s) { return s.W_p_target.y(); }},
      {"target_z_m", [](const EpisodeSample& s) { return s.W_p_target.z(); }},
      {"elbow_x_m", [](const EpisodeSample& s) { return s.W_p_elbow.x(); }},
      {"elbow_y_m", [](const EpisodeSample& s) { return s.W_p_elbow.y(); }},
      {"elbow_z_m", [](const EpisodeSample& s) { return s.W_p_elbow.z(); }},
      {"elbow_est_x_m", [](const EpisodeSample& s) { return s.W_p_elbow_estimate.x(); }},
      {"elbow_est_y_m", [](const EpisodeSample& s) { return s.W_p_elbow_estimate.y(); }},
      {"elbow_est_z_m", [](const EpisodeSample& s) { return s.W_p_elbow_estimate.z(); }},
      {"encircles", [](const EpisodeSample& s) { return s.encircles ? 1.0 : 0.0; }},
      {"upper_arm_ratio", [](const EpisodeSample& s) { return s.upper_arm_ratio; }},
      {"whole_arm_ratio", [](const EpisodeSample& s) { return s.whole_arm_ratio; }},
      {"seam_gap_m", [](const EpisodeSample& s) { return s.seam_gap_m; }},
      {"from_elbow_m", [](const EpisodeSample& s) { return s.from_elbow_m; }},
      {"ring_speed_mps", [](const EpisodeSample& s) { return s.ring_speed_mps; }},
      {"penetration_m", [](const EpisodeSample& s) { return s.penetration_m; }},
      {"ring_x_m", [](const EpisodeSample& s) { return s.W_c_ring.x(); }},
      {"ring_y_m", [](const EpisodeSample& s) { return s.W_c_ring.y(); }},
      {"ring_z_m", [](const EpisodeSample& s) { return s.W_c_ring.z(); }},
      {"shoulder_x_m", [](const EpisodeSample& s) { return s.W_p_shoulder.x(); }},
      {"shoulder_y_m", [](const EpisodeSample& s) { return s.W_p_shoulder.y(); }},
      {"shoulder_z_m", [](const EpisodeSample& s) { return s.W_p_shoulder.z(); }},
      {"hand_x_m", [](const EpisodeSample& s) { return s.W_p_hand.x(); }},
      {"hand_y_m", [](const EpisodeSample& s) { return s.W_p_hand.y(); }},
      {"hand_z_m", [](const EpisodeSample& s) { return s.W_p_hand.z(); }},
      {"pull_x_N", [](const EpisodeSample& s) { return s.W_f_pull.x(); }},
      {"pull_y_N", [](const EpisodeSample& s) { return s.W_f_pull.y(); }},
      {"pull_z_N", [](const EpisodeSample& s) { return s.W_f_pull.z(); }},
      {"force_on_arm_x_N", [](const EpisodeSample& s) { return s.W_f_arm.x(); }},
      {"force_on_arm_y_N", [](const EpisodeSample& s) { return s.W_f_arm.y(); }},
      {"force_on_arm_z_N", [](const EpisodeSample& s) { return s.W_f_arm.z(); }},
      {"wrist_force_N", [](const EpisodeSample& s) { return s.wrist_force_N; }},
      {"shoulder_torque_Nm", [](const EpisodeSample& s) { return s.shoulder_torque_Nm; }},
      {"elbow_torque_Nm", [](const EpisodeSample& s) { return s.elbow_torque_Nm; }},
  }};
  return columns;
}

void writeEpisodeOutputs(const std::string& dir, const Scenario& sc, const EpisodeResult& r,
                         const EpisodeGeometry* geometry) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> cols;
  for (const TimeSeriesColumn& c : timeSeriesColumns())
    cols.emplace_back(c.name);
  std::vector<std::vector<double>> rows;
  rows.reserve(r.samples.size());
  for (const EpisodeSample& s : r.samples) {
    std::vector<double>& row = rows.emplace_back();
    row.reserve(cols.size());
    for (const TimeSeriesColumn& c : timeSeriesColumns())
      row.push_back(c.value(s));
  }
  writeCsvAtomic((std::filesystem::path(dir) / "timeseries.csv").string(), cols, rows);
  if (geometry)
    writeEpisodeGeometry(dir, *geometry);
  writeFileAtomic((std::filesystem::path(dir) / "results.json").string(),
                  episodeResultsJson(sc, r).dump(2) + "\n");
}

}  // namespace armscye
