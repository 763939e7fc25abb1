// Sweep results as tables: outcome counts overall, success rate with Wilson 95% intervals per
// axis value and per pair of axis values, and failure breakdowns by label. The pair tables are
// long-format grids (one row per value pair) from which a heat map is drawn directly.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/sweep_spec.hpp"

namespace armscye {

/// Two-sided score interval of a binomial proportion; [0, 1] bounds, {0, 1} for n = 0.
struct WilsonInterval {
  double low = 0.0;
  double high = 1.0;
};

/// Wilson score interval of `successes` out of `n`; z = 1.96 gives 95%.
WilsonInterval wilsonInterval(std::size_t successes, std::size_t n, double z = 1.959963984540054);

/// Outcomes of the jobs that share some axis values.
struct SummaryCell {
  std::vector<std::string> values;  ///< one per key of the table
  std::size_t n = 0;
  std::size_t successes = 0;
  std::map<std::string, std::size_t> labels;  ///< count per outcome label
  double successRate() const {
    return n ? static_cast<double>(successes) / static_cast<double>(n) : 0.0;
  }
};

/// One table: cells over the values of one key (per axis) or two keys (per pair), in spec order
/// of the values; cells without results are left out.
struct SummaryTable {
  std::vector<std::string> keys;
  std::vector<SummaryCell> cells;
};

struct SweepSummary {
  std::string success_label = "success";
  std::vector<std::string> labels;  ///< every label seen: the success label first, then sorted
  SummaryCell overall;
  std::vector<SummaryTable> per_axis;
  std::vector<SummaryTable> per_pair;  ///< pairs of axes not zipped together
};

/// Summarises result lines (as written by runSweep) over `axes`; values missing from `axes`'
/// value lists follow them in order of appearance.
SweepSummary summarizeResults(const std::vector<nlohmann::json>& results,
                              const std::vector<SweepAxis>& axes,
                              const std::string& success_label = "success");

/// The axes recorded in DIR/sweep.json; when it is missing, the params keys of the results.
std::vector<SweepAxis> sweepAxes(const std::filesystem::path& dir,
                                 const std::vector<nlohmann::json>& results);

/// Writes the tables as CSV into `out_dir` and returns the files written:
///   overall.csv            label, count, fraction
///   failures.csv           label, count, fraction_of_failures, fraction_of_jobs
///   axis_<key>.csv         <key>, n, successes, success_rate, wilson95_low, wilson95_high,
///                          then one count column per label
///   pair_<a>__<b>.csv      <a>, <b>, then the same columns
std::vector<std::filesystem::path> writeSummaryCsv(const SweepSummary& summary,
                                                   const std::filesystem::path& out_dir);

/// Writes one row per job (a pandas-ready flat table): job_id, seed, label, exit_code, signal,
/// episode_wall_time_s, process_wall_time_s, then one column per parameter key and one per
/// scalar metric (sorted names). Numbers are numbers, booleans true/false, missing cells empty.
std::filesystem::path writeJobsCsv(const std::vector<nlohmann::json>& results,
                                   const std::filesystem::path& path);

/// The typed JSON value of a parameter's text, as YAML reads a plain scalar: true/false a
/// boolean, an integer an integer, a finite number a number, anything else the text itself.
nlohmann::json typedParamValue(const std::string& text);

/// A key made safe for a file name (characters other than [A-Za-z0-9._-] become '_').
std::string fileSafeKey(const std::string& key);

}  // namespace armscye
