// What an episode leaves on disk: DIR/results.json (label, events, metrics, scenario summary)
// and DIR/timeseries.csv (one row per sample), optionally DIR/geometry_*.npy (cloth nodes and
// skeleton per sample: engine/episode/geometry_recorder.hpp). All are written atomically
// (temporary name, then rename), so a killed run never leaves a truncated file under the final
// name.
#pragma once

#include <array>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/episode/episode.hpp"
#include "engine/episode/scenario.hpp"

namespace armscye {

inline constexpr int kResultsFormatVersion = 1;

/// The results.json document. Timing fields: metrics.wall_time_s only.
nlohmann::json episodeResultsJson(const Scenario& scenario, const EpisodeResult& result);

/// One column of timeseries.csv: its name, with the unit, and how a sample gives its value.
struct TimeSeriesColumn {
  const char* name;
  double (*value)(const EpisodeSample&);
};
/// timeseries.csv's columns in their order: the CSV writer and the Python binding's
/// EpisodeResult.timeseries() both read this one table.
const std::array<TimeSeriesColumn, 51>& timeSeriesColumns();

/// Writes results.json and timeseries.csv into `dir` (created if missing), and the
/// geometry_*.npy files when `geometry` is given (writeEpisodeGeometry). results.json comes
/// last, so a folder with it holds every other file complete.
void writeEpisodeOutputs(const std::string& dir, const Scenario& scenario,
                         const EpisodeResult& result, const EpisodeGeometry* geometry = nullptr);

}  // namespace armscye
