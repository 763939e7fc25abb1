#include "engine/episode/episode_summary.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "engine/io/csv_table.hpp"

namespace armscye {

namespace {

// The metrics written as numbers, by key: one table for writing and reading, so the two cannot
// drift apart. wall_time_s is a top-level key of the line; cloth_steps is an integer.
using MetricField = std::pair<const char*, double EpisodeMetrics::*>;
constexpr std::array<MetricField, 15> kMetricFields = {{
    {"progress_final", &EpisodeMetrics::progress_final},
    {"progress_min_final", &EpisodeMetrics::progress_min_final},
    {"progress_max", &EpisodeMetrics::progress_max},
    {"winding_final", &EpisodeMetrics::winding_final},
    {"psi_initial_deg", &EpisodeMetrics::psi_initial_deg},
    {"psi_final_deg", &EpisodeMetrics::psi_final_deg},
    {"psi_at_elbow_passage_deg", &EpisodeMetrics::psi_at_elbow_passage_deg},
    {"estimator_error_max_m", &EpisodeMetrics::estimator_error_max_m},
    {"estimator_error_avg_m", &EpisodeMetrics::estimator_error_avg_m},
    {"peak_pull_N", &EpisodeMetrics::peak_pull_N},
    {"peak_force_on_arm_N", &EpisodeMetrics::peak_force_on_arm_N},
    {"min_clearance_m", &EpisodeMetrics::min_clearance_m},
    {"path_length_m", &EpisodeMetrics::path_length_m},
    {"policy_progress_final", &EpisodeMetrics::policy_progress_final},
    {"sim_time_s", &EpisodeMetrics::sim_time_s},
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
  const nlohmann::json& steps = member(j, "cloth_steps", "metrics.cloth_steps");
  if (!steps.is_number_integer())
    badKey("metrics.cloth_steps", "an integer");
  m.cloth_steps = steps.get<long long>();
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
  j["cloth_steps"] = metrics.cloth_steps;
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
