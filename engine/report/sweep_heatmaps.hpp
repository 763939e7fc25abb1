// PNG heat maps of a sweep's success rate over each pair of axes (figures.hpp heatMap, flat
// cells annotated with their rate). Numeric axes keep their values as coordinates; other axes
// are drawn at positions 0, 1, ... with the value names in the axis label.
#pragma once

#include <filesystem>
#include <vector>

#include "engine/io/sweep_summary.hpp"

namespace armscye {

/// Writes heatmap_<a>__<b>.png into `out_dir` for every pair table with at least 2 x 2 values
/// and a result in every cell; returns the files written.
std::vector<std::filesystem::path> writeSweepHeatMaps(const SweepSummary& summary,
                                                      const std::filesystem::path& out_dir);

}  // namespace armscye
