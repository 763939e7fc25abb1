#include "engine/episode/episode_summary.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "engine/io/csv_table.hpp"

namespace armscye {

namespace {

// The metrics written as numbers, by key: one table for writing and reading, so the two cannot
// drift apart. wall_time_s is a top-level key of the line; cloth_steps is an integer.
using MetricField = std::pair<const char*, double EpisodeMetrics::*>;
constexpr std::array<MetricField, 28> kMetricFields = {{
    {"progress_final", &EpisodeMetrics::progress_final},
    {"progress_min_final", &EpisodeMetrics::progress_min_final},
    {"progress_max", &EpisodeMetrics::progress_max},
    {"winding_final", &EpisodeMetrics::winding_final},
    {"psi_initial_deg", &EpisodeMetrics::psi_initial_deg},
    {"psi_final_deg", &EpisodeMetrics::psi_final_deg},
    {"estimator_error_max_m", &EpisodeMetrics::estimator_error_max_m},
    {"estimator_error_avg_m", &EpisodeMetrics::estimator_error_avg_m},
    {"peak_pull_N", &EpisodeMetrics::peak_pull_N},
    {"grasp_lag_max_m", &EpisodeMetrics::grasp_lag_max_m},
    {"peak_force_on_arm_N", &EpisodeMetrics::peak_force_on_arm_N},
    {"min_clearance_m", &EpisodeMetrics::min_clearance_m},
    {"path_length_m", &EpisodeMetrics::path_length_m},
    {"policy_progress_final", &EpisodeMetrics::policy_progress_final},
    {"upper_arm_ratio_final", &EpisodeMetrics::upper_arm_ratio_final},
    {"whole_arm_ratio_final", &EpisodeMetrics::whole_arm_ratio_final},
    {"seam_gap_final_m", &EpisodeMetrics::seam_gap_final_m},
    {"ring_speed_final_mps", &EpisodeMetrics::ring_speed_final_mps},
    {"penetration_max_m", &EpisodeMetrics::penetration_max_m},
    {"penetration_p99_m", &EpisodeMetrics::penetration_p99_m},
    {"pull_time_above_s", &EpisodeMetrics::pull_time_above_s},
    {"peak_wrist_force_N", &EpisodeMetrics::peak_wrist_force_N},
    {"wrist_force_time_above_s", &EpisodeMetrics::wrist_force_time_above_s},
    {"peak_shoulder_torque_Nm", &EpisodeMetrics::peak_shoulder_torque_Nm},
    {"shoulder_torque_time_above_s", &EpisodeMetrics::shoulder_torque_time_above_s},
    {"peak_elbow_torque_Nm", &EpisodeMetrics::peak_elbow_torque_Nm},
    {"elbow_torque_time_above_s", &EpisodeMetrics::elbow_torque_time_above_s},
    {"sim_time_s", &EpisodeMetrics::sim_time_s},
}};
// The metrics that may be missing (no elbow passage, no rest, no convergence): JSON null, an
// empty CSV cell, never a number that could pass for a measurement.
using OptionalField = std::pair<const char*, std::optional<double> EpisodeMetrics::*>;
constexpr std::array<OptionalField, 6> kOptionalMetricFields = {{
    {"psi_at_elbow_passage_deg", &EpisodeMetrics::psi_at_elbow_passage_deg},
    {"time_to_rest_s", &EpisodeMetrics::time_to_rest_s},
    {"gripper_path_end_gap_m", &EpisodeMetrics::gripper_path_end_gap_m},
    {"path_end_shift_m", &EpisodeMetrics::path_end_shift_m},
    {"time_to_converge_s", &EpisodeMetrics::time_to_converge_s},
    {"gate_wait_s", &EpisodeMetrics::gate_wait_s},
}};
using FlagField = std::pair<const char*, bool EpisodeMetrics::*>;
constexpr std::array<FlagField, 2> kMetricFlags = {{
    {"encircles_final", &EpisodeMetrics::encircles_final},
    {"not_at_rest", &EpisodeMetrics::not_at_rest},
}};
// One coverage snapshot after convergence, by key.
using SnapshotField = std::pair<const char*, double CoverageSnapshot::*>;
constexpr std::array<SnapshotField, 6> kSnapshotFields = {{
    {"t_s", &CoverageSnapshot::t_s},
    {"upper_arm_ratio", &CoverageSnapshot::upper_arm_ratio},
    {"whole_arm_ratio", &CoverageSnapshot::whole_arm_ratio},
    {"seam_gap_m", &CoverageSnapshot::seam_gap_m},
    {"ring_speed_mps", &CoverageSnapshot::ring_speed_mps},
    {"winding", &CoverageSnapshot::winding},
}};

}  // namespace

std::string stateHashText(std::uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

namespace {

[[noreturn]] void badKey(const std::string& key, const std::string& expected) {
  throw InputError("episode summary: " + key + ": expected " + expected);
}

// The member `key` of object `j`; `path` is the key's full name in messages.
const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.is_object())
    badKey(path.substr(0, path.rfind('.')), "an object");
  const auto it = j.find(key);
  if (it == j.end())
    badKey(path, "a value (the key is missing)");
  return *it;
}

std::string text(const nlohmann::json& j, const char* key, const std::string& prefix = "") {
  const nlohmann::json& v = member(j, key, prefix + key);
  if (!v.is_string())
    badKey(prefix + key, "a string");
  return v.get<std::string>();
}

// NaN is written as null by the JSON library; read it back as NaN.
double number(const nlohmann::json& j, const char* key, const std::string& prefix = "") {
  const nlohmann::json& v = member(j, key, prefix + key);
  if (v.is_null())
    return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number())
    badKey(prefix + key, "a number");
  return v.get<double>();
}

std::optional<double> optionalNumber(const nlohmann::json& j, const char* key,
                                     const std::string& prefix = "") {
  const nlohmann::json& v = member(j, key, prefix + key);
  if (v.is_null())
    return std::nullopt;
  if (!v.is_number())
    badKey(prefix + key, "a number or null");
  return v.get<double>();
}

bool flag(const nlohmann::json& j, const char* key, const std::string& prefix = "") {
  const nlohmann::json& v = member(j, key, prefix + key);
  if (!v.is_boolean())
    badKey(prefix + key, "true or false");
  return v.get<bool>();
}

std::uint64_t stateHash(const nlohmann::json& j) {
  const std::string s = text(j, "state_hash");
  if (s.size() != 16 || s.find_first_not_of("0123456789abcdef") != std::string::npos)
    badKey("state_hash", "16 lower-case hex digits, got \"" + s + "\"");
  return std::stoull(s, nullptr, 16);
}

EpisodeMetrics metricsFromJson(const nlohmann::json& line) {
  const nlohmann::json& j = member(line, "metrics", "metrics");
  EpisodeMetrics m;
  for (const auto& [key, field] : kMetricFields)
    m.*field = number(j, key, "metrics.");
  for (const auto& [key, field] : kOptionalMetricFields)
    m.*field = optionalNumber(j, key, "metrics.");
  const nlohmann::json& steps = member(j, "cloth_steps", "metrics.cloth_steps");
  if (!steps.is_number_integer())
    badKey("metrics.cloth_steps", "an integer");
  m.cloth_steps = steps.get<long long>();
  for (const auto& [key, field] : kMetricFlags)
    m.*field = flag(j, key, "metrics.");
  // after_converged: the snapshots reached, each named by its offset after_s
  const nlohmann::json& after = member(j, "after_converged", "metrics.after_converged");
  if (!after.is_array())
    badKey("metrics.after_converged", "an array of coverage snapshots");
  for (const nlohmann::json& a : after) {
    const std::string prefix = "metrics.after_converged[].";
    const double after_s = number(a, "after_s", prefix);
    std::size_t k = 0;
    while (k < kAfterConverged_s.size() && kAfterConverged_s[k] != after_s)
      ++k;
    if (k == kAfterConverged_s.size())
      badKey(prefix + "after_s", "one of 0, 1, 2, 4");
    CoverageSnapshot& snap = m.after_converged[k];
    for (const auto& [key, field] : kSnapshotFields)
      snap.*field = number(a, key, prefix);
    snap.encircles = flag(a, "encircles", prefix);
  }
  m.wall_time_s = number(line, "wall_time_s");
  return m;
}

EpisodeRunSummary runFromJson(const nlohmann::json& line) {
  EpisodeRunSummary run;
  run.metrics = metricsFromJson(line);
  run.state_hash = stateHash(line);
  run.s_elbow_begin = number(line, "s_elbow_begin");
  run.s_elbow_end = number(line, "s_elbow_end");
  const nlohmann::json& events = member(line, "events", "events");
  if (!events.is_array())
    badKey("events", "an array of event types");
  for (const nlohmann::json& e : events) {
    if (!e.is_string())
      badKey("events", "an array of event types (strings)");
    run.events.push_back(e.get<std::string>());
  }
  return run;
}

}  // namespace

const EpisodeMetrics& EpisodeSummary::metrics() const {
  if (!run)
    throw std::logic_error("episode " + name + " (" + outcome + ") has no metrics");
  return run->metrics;
}

EpisodeSummary summarizeEpisode(const std::string& name, const nlohmann::json& params,
                                const EpisodeResult& result, double s_elbow_begin,
                                double s_elbow_end) {
  EpisodeRunSummary run;
  run.metrics = result.metrics;
  run.state_hash = result.state_hash;
  run.s_elbow_begin = s_elbow_begin;
  run.s_elbow_end = s_elbow_end;
  for (const EpisodeEvent& e : result.events)
    run.events.push_back(e.type);
  return {name, params, outcomeName(result.outcome), result.detail, std::move(run)};
}

nlohmann::json episodeMetricsJson(const EpisodeMetrics& metrics) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, field] : kMetricFields)
    j[key] = metrics.*field;
  for (const auto& [key, field] : kOptionalMetricFields)
    j[key] = (metrics.*field) ? nlohmann::json(*(metrics.*field)) : nlohmann::json(nullptr);
  j["cloth_steps"] = metrics.cloth_steps;
  for (const auto& [key, field] : kMetricFlags)
    j[key] = metrics.*field;
  nlohmann::json after = nlohmann::json::array();
  for (std::size_t k = 0; k < kAfterConverged_s.size(); ++k) {
    const CoverageSnapshot& snap = metrics.after_converged[k];
    if (snap.t_s < 0.0)
      continue;  // the episode ended before this time
    nlohmann::json a = {{"after_s", kAfterConverged_s[k]}, {"encircles", snap.encircles}};
    for (const auto& [key, field] : kSnapshotFields)
      a[key] = snap.*field;
    after.push_back(std::move(a));
  }
  j["after_converged"] = std::move(after);
  return j;
}

nlohmann::json toJson(const EpisodeSummary& summary) {
  nlohmann::json j = {{"name", summary.name},
                      {"params", summary.params},
                      {"outcome", summary.outcome},
                      {"detail", summary.detail}};
  if (!summary.run)
    return j;
  const EpisodeRunSummary& run = *summary.run;
  j["metrics"] = episodeMetricsJson(run.metrics);
  j["wall_time_s"] = run.metrics.wall_time_s;
  j["state_hash"] = stateHashText(run.state_hash);
  j["s_elbow_begin"] = run.s_elbow_begin;
  j["s_elbow_end"] = run.s_elbow_end;
  j["events"] = run.events;
  return j;
}

nlohmann::json toJson(const std::vector<EpisodeSummary>& summaries) {
  nlohmann::json j = nlohmann::json::array();
  for (const EpisodeSummary& s : summaries)
    j.push_back(toJson(s));
  return j;
}

EpisodeSummary episodeSummaryFromJson(const nlohmann::json& line) {
  if (!line.is_object())
    throw InputError("episode summary: expected a JSON object, got " +
                     std::string(line.type_name()));
  EpisodeSummary s;
  s.name = text(line, "name");
  s.params = member(line, "params", "params");
  s.outcome = text(line, "outcome");
  s.detail = text(line, "detail");
  // An episode that crashed or could not be built has no run keys.
  if (line.contains("metrics"))
    s.run = runFromJson(line);
  return s;
}

}  // namespace armscye
