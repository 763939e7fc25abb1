// The typed summary of one experiment episode, and its JSON "result line": what a child process
// sends to the experiment (runEpisodes) and what the experiments write into their results.json
// "episodes" arrays. The JSON is written and read only here.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/episode/episode_result.hpp"

namespace armscye {

/// What an episode that was built and ran to its end measured.
struct EpisodeRunSummary {
  EpisodeMetrics metrics;           ///< metrics.wall_time_s: the episode's own wall time [s]
  std::uint64_t state_hash = 0;     ///< DressingScene::stateHash at the end
  double s_elbow_begin = 0.0;       ///< progress where the elbow segment begins [-]
  double s_elbow_end = 0.0;         ///< progress where it ends [-]
  std::vector<std::string> events;  ///< event types, in order
};

/// One episode of an experiment as the experiment sees it.
struct EpisodeSummary {
  std::string name;                                  ///< the job's name (its output folder)
  nlohmann::json params = nlohmann::json::object();  ///< the job's parameters, copied
  std::string outcome;  ///< outcomeName(...), or kCrashedLabel / kSetupFailureLabel
  std::string detail;   ///< why the label was given
  /// Absent for an episode that crashed or could not be built.
  std::optional<EpisodeRunSummary> run;

  /// The run's metrics; std::logic_error naming the episode when it has none.
  const EpisodeMetrics& metrics() const;
};

/// The summary of a finished episode.
EpisodeSummary summarizeEpisode(const std::string& name, const nlohmann::json& params,
                                const EpisodeResult& result, double s_elbow_begin,
                                double s_elbow_end);

/// The "metrics" object of results.json and of the result line (wall_time_s is not in it).
nlohmann::json episodeMetricsJson(const EpisodeMetrics& metrics);

/// A state hash as results files write it: 16 lower-case hex digits.
std::string stateHashText(std::uint64_t hash);

/// The result line: name, params, outcome, detail and, for an episode that ran, metrics,
/// wall_time_s, state_hash (16 hex digits), s_elbow_begin, s_elbow_end, events (types).
nlohmann::json toJson(const EpisodeSummary& summary);
nlohmann::json toJson(const std::vector<EpisodeSummary>& summaries);

/// Reads a result line (NaN numbers, written as null, read back as NaN). Throws InputError
/// naming the key ("episode summary: metrics.peak_pull_N: expected a number") on a missing key
/// or a value of the wrong type.
EpisodeSummary episodeSummaryFromJson(const nlohmann::json& line);

}  // namespace armscye
