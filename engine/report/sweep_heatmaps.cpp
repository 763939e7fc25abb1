#include "engine/report/sweep_heatmaps.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "engine/report/figures.hpp"

namespace armscye {
namespace {

/// Coordinates of an axis' values: the numbers when all are numbers in increasing order, else
/// 0, 1, ...; `label` gets the value names in the second case.
std::vector<double> coordinates(const std::vector<std::string>& values, std::string& label) {
  std::vector<double> numbers;
  bool numeric = true;
  for (const auto& v : values) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    numeric =
        numeric && end && *end == '\0' && !v.empty() && (numbers.empty() || x > numbers.back());
    numbers.push_back(x);
  }
  if (numeric)
    return numbers;
  std::string names;
  for (std::size_t i = 0; i < values.size(); ++i) {
    names += (i ? ", " : "") + std::to_string(i) + "=" + values[i];
    numbers[i] = static_cast<double>(i);
  }
  label += " (" + names + ")";
  return numbers;
}

}  // namespace

std::vector<std::filesystem::path> writeSweepHeatMaps(const SweepSummary& summary,
                                                      const std::filesystem::path& out_dir) {
  std::vector<std::filesystem::path> written;
  for (const auto& t : summary.per_pair) {
    // Values in table order (the spec's order), x = first key, y = second key.
    std::vector<std::string> xs, ys;
    std::map<std::pair<std::string, std::string>, double> rate;
    for (const auto& c : t.cells) {
      if (std::find(xs.begin(), xs.end(), c.values[0]) == xs.end())
        xs.push_back(c.values[0]);
      if (std::find(ys.begin(), ys.end(), c.values[1]) == ys.end())
        ys.push_back(c.values[1]);
      rate[{c.values[0], c.values[1]}] = c.successRate();
    }
    if (xs.size() < 2 || ys.size() < 2 || rate.size() != xs.size() * ys.size())
      continue;
    HeatMapConfig config;
    config.plot.title = "success rate";
    config.plot.x_label = t.keys[0];
    config.plot.y_label = t.keys[1];
    config.plot.grid = false;
    config.colour_bar_label = "success rate";
    config.value_range = std::make_pair(0.0, 1.0);
    config.contour_levels = 0;
    config.smooth = false;
    config.annotate_cells = xs.size() * ys.size() <= 144;
    Grid2D grid;
    grid.x = coordinates(xs, config.plot.x_label);
    grid.y = coordinates(ys, config.plot.y_label);
    for (const auto& y : ys) {
      for (const auto& x : xs)
        grid.values.push_back(rate.at({x, y}));
    }
    const auto path =
        out_dir / ("heatmap_" + fileSafeKey(t.keys[0]) + "__" + fileSafeKey(t.keys[1]) + ".png");
    std::filesystem::create_directories(out_dir);
    if (!cv::imwrite(path.string(), heatMap(grid, config)))
      throw std::runtime_error(path.string() + ": cannot write the heat map");
    written.push_back(path);
  }
  return written;
}

}  // namespace armscye
