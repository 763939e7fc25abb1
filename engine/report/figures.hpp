// Report figures drawn with OpenCV: line plots, 2-D path plots, heat maps with contours, and bar
// charts with error bars and stacked breakdowns. Generic over data vectors so experiments call
// them with their own numbers; the paper's figures map onto them as
//   Fig. 11 (estimated vs true elbow x, y, z over time)     -> linePlot
//   Fig. 13 (demonstrations, dl and dtheta vs s)             -> linePlot
//   Fig. 10 (postures and paths projected on the arm plane)  -> pathPlot
//   Fig. 14 (GMR surfaces over (s, psi)), success sweeps     -> heatMap
//   Table IV / Fig. 15 (success with 95% intervals, failures) -> barChart
// Output: 8-bit BGR images; drawing is single-threaded, so the same data give the same pixels.
// Bad data (empty series, mismatched lengths, NaN or infinite values) throw std::invalid_argument
// naming the series.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/report/renderer.hpp"

namespace armscye {

enum class Marker { none, circle, square, triangle, cross };
enum class LineStyle { solid, dashed, none };

/// One data series. An unset colour takes the next colour of the default palette.
struct Series {
  std::string label;  ///< legend entry (empty: not in the legend)
  std::vector<double> x;
  std::vector<double> y;  ///< same length as x
  std::optional<Colour> colour;
  LineStyle line = LineStyle::solid;
  Marker marker = Marker::none;
  int thickness_px = 2;
  int marker_size_px = 5;
};

/// A labelled point drawn on top (e.g. the transition point of Fig. 10).
struct PointAnnotation {
  std::string label;
  double x = 0.0;
  double y = 0.0;
  Colour colour{200, 30, 30};
  Marker marker = Marker::cross;
  int marker_size_px = 9;
};

/// Shared layout of all plots.
struct PlotConfig {
  int width_px = 1000;
  int height_px = 700;
  std::string title;
  std::string x_label;
  std::string y_label;
  std::optional<std::pair<double, double>> x_range;  ///< default: data range with a margin
  std::optional<std::pair<double, double>> y_range;
  /// One unit as long in x as in y (paths in a plane); unset: pathPlot yes, the others no.
  std::optional<bool> equal_aspect;
  bool grid = true;
  bool legend = true;
  double font_scale = 0.6;  ///< tick labels; axis labels x1.15, title x1.4
  Colour background{255, 255, 255};
};

/// Multi-series line plot with axes, ticks, labels, legend and title.
cv::Mat linePlot(const std::vector<Series>& series, const PlotConfig& config = {});

/// 2-D paths with markers and annotated points; equal aspect unless the config says otherwise.
cv::Mat pathPlot(const std::vector<Series>& paths, const std::vector<PointAnnotation>& points,
                 PlotConfig config = {});

/// Values on a regular grid: `values[iy * x.size() + ix]` at (x[ix], y[iy]); x and y strictly
/// increasing.
struct Grid2D {
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> values;
};

struct HeatMapConfig {
  PlotConfig plot;
  std::string colour_bar_label;
  std::optional<std::pair<double, double>> value_range;  ///< default: min..max of the data
  int contour_levels = 8;              ///< evenly spaced levels inside the range (0 = none)
  std::vector<double> contour_values;  ///< explicit levels (override contour_levels)
  bool smooth = true;           ///< bilinear between grid points (surfaces) vs flat cells (sweeps)
  bool annotate_cells = false;  ///< print each cell's value (flat cells only; small grids)
  int annotate_decimals = 2;
};

/// Heat map (viridis) with a colour bar and contour lines (marching squares, labelled).
cv::Mat heatMap(const Grid2D& grid, const HeatMapConfig& config = {});

/// One bar: stacked segments from the bottom (one per BarChartConfig::stack_labels entry, or a
/// single value), with an optional interval [low, high] drawn as an error bar.
struct Bar {
  std::string label;
  std::vector<double> stack;  ///< segment heights, bottom first (>= 0 for more than one)
  std::optional<std::pair<double, double>> interval;  ///< e.g. a 95% confidence interval
};

struct BarChartConfig {
  PlotConfig plot;
  std::vector<std::string> stack_labels;  ///< legend of the stacked segments (may be empty)
  std::vector<Colour> stack_colours;      ///< default: the palette
  bool annotate_totals = true;            ///< print each bar's total above it
  int annotate_decimals = 2;
};

/// Bar chart with stacked segments and error bars. Throws when bars have different stack
/// sizes, a stack does not match stack_labels, or an interval is not ordered.
cv::Mat barChart(const std::vector<Bar>& bars, const BarChartConfig& config = {});

/// The default palette's colour `i` (cycled; tab10-like).
Colour paletteColour(std::size_t i);

/// "Nice" tick positions (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace armscye
