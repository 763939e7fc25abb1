#include "engine/report/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace armscye {
namespace {

namespace fs = std::filesystem;

// Pixels within `tol` of a colour (BGR image, sRGB colour).
int countColour(const cv::Mat& image, const Colour& c, int tol = 8) {
  cv::Mat mask;
  cv::inRange(image, cv::Scalar(c.b - tol, c.g - tol, c.r - tol),
              cv::Scalar(c.b + tol, c.g + tol, c.r + tol), mask);
  return cv::countNonZero(mask);
}

int countNonWhite(const cv::Mat& image) {
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey < 250);
}

void save(const cv::Mat& image, const std::string& name) {
  const fs::path dir = fs::path(ARMSCYE_BINARY_DIR) / "test_output" / "figures_test";
  fs::create_directories(dir);
  writeImageAtomic((dir / name).string(), image);
}

std::vector<Series> elbowSeries() {
  std::vector<Series> out;
  const char* names[] = {"x true", "x estimated"};
  for (int k = 0; k < 2; ++k) {
    Series s;
    s.label = names[k];
    for (int i = 0; i <= 100; ++i) {
      const double t = 0.05 * i;
      s.x.push_back(t);
      s.y.push_back(0.3 + 0.1 * std::sin(t) + (k == 1 ? 0.01 * std::cos(3 * t) : 0.0));
    }
    s.line = k == 0 ? LineStyle::solid : LineStyle::dashed;
    out.push_back(s);
  }
  return out;
}

TEST(Figures, LinePlotHasSizeDataAndLegend) {
  PlotConfig cfg;
  cfg.title = "Elbow position";
  cfg.x_label = "time [s]";
  cfg.y_label = "x [m]";
  const cv::Mat img = linePlot(elbowSeries(), cfg);
  save(img, "line_plot.png");
  ASSERT_EQ(img.size(), cv::Size(1000, 700));
  ASSERT_EQ(img.type(), CV_8UC3);
  // Both palette colours appear; the legend (top right of the plot area) holds both samples.
  EXPECT_GT(countColour(img, paletteColour(0)), 500);
  EXPECT_GT(countColour(img, paletteColour(1)), 200);
  const cv::Mat legend = img(cv::Rect(700, 60, 280, 120));
  EXPECT_GT(countColour(legend, paletteColour(0)), 20);
  EXPECT_GT(countColour(legend, paletteColour(1)), 10);
  EXPECT_GT(countNonWhite(legend), 200);  // text
  // Same data, same pixels.
  EXPECT_EQ(cv::norm(img, linePlot(elbowSeries(), cfg), cv::NORM_INF), 0.0);
}

TEST(Figures, PathPlotKeepsEqualAspectAndMarksPoints) {
  Series circle;
  circle.label = "unit circle";
  for (int i = 0; i <= 72; ++i) {
    circle.x.push_back(std::cos(i * std::numbers::pi / 36));
    circle.y.push_back(std::sin(i * std::numbers::pi / 36));
  }
  circle.marker = Marker::circle;
  circle.marker_size_px = 3;
  PointAnnotation transition{"transition", 0.0, 0.0, {200, 30, 30}, Marker::cross, 9};
  PlotConfig cfg;
  cfg.legend = false;
  const cv::Mat img = pathPlot({circle}, {transition}, cfg);
  save(img, "path_plot.png");
  cv::Mat mask;
  const Colour c = paletteColour(0);
  cv::inRange(img, cv::Scalar(c.b - 8, c.g - 8, c.r - 8), cv::Scalar(c.b + 8, c.g + 8, c.r + 8),
              mask);
  const cv::Rect box = cv::boundingRect(mask);
  // Equal aspect: the circle's bounding box is square in pixels.
  EXPECT_NEAR(static_cast<double>(box.width) / box.height, 1.0, 0.05);
  EXPECT_GT(countColour(img, {200, 30, 30}), 30);
}

TEST(Figures, HeatMapShowsColourBarAndContours) {
  Grid2D g;
  for (int i = 0; i < 21; ++i)
    g.x.push_back(i / 20.0);
  for (int j = 0; j < 16; ++j)
    g.y.push_back(1.0 + 2.0 * j / 15.0);
  for (double y : g.y) {
    for (double x : g.x)
      g.values.push_back(std::sin(3 * x) * std::cos(y));
  }
  HeatMapConfig cfg;
  cfg.plot.title = "GMR delta l";
  cfg.plot.x_label = "s";
  cfg.plot.y_label = "psi [rad]";
  cfg.colour_bar_label = "dl [m]";
  const cv::Mat img = heatMap(g, cfg);
  save(img, "heat_map.png");
  ASSERT_EQ(img.size(), cv::Size(1000, 700));
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 60.0);
  // Contours are white lines inside the coloured area.
  EXPECT_GT(countColour(img(cv::Rect(150, 100, 600, 450)), {255, 255, 255}, 3), 300);

  HeatMapConfig cells;
  cells.smooth = false;
  cells.annotate_cells = true;
  cells.contour_levels = 0;
  Grid2D small{{0.0, 1.0, 2.0}, {0.0, 1.0}, {0.1, 0.5, 0.9, 0.2, 0.6, 1.0}};
  const cv::Mat sweep = heatMap(small, cells);
  save(sweep, "sweep_heat_map.png");
  EXPECT_EQ(sweep.size(), cv::Size(1000, 700));
}

TEST(Figures, BarChartWithIntervalsAndStacks) {
  std::vector<Bar> rates = {{"GMR", {0.9}, {{0.75, 0.97}}},
                            {"TP-GMM", {0.55}, {{0.35, 0.73}}},
                            {"inner only", {0.3}, {{0.15, 0.5}}}};
  BarChartConfig cfg;
  cfg.plot.title = "Success rate";
  cfg.plot.y_label = "rate";
  const cv::Mat img = barChart(rates, cfg);
  save(img, "bar_chart.png");
  ASSERT_EQ(img.size(), cv::Size(1000, 700));
  EXPECT_GT(countColour(img, paletteColour(0)), 20000);

  std::vector<Bar> failures = {{"GMR", {1, 1, 0}, {}}, {"TP-GMM", {4, 3, 2}, {}}};
  BarChartConfig stacked;
  stacked.stack_labels = {"stuck at hand", "stuck at elbow", "slipped"};
  const cv::Mat st = barChart(failures, stacked);
  save(st, "failure_breakdown.png");
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_GT(countColour(st, paletteColour(k)), 1000);
}

TEST(Figures, BadInputsThrow) {
  EXPECT_THROW(linePlot({}), std::invalid_argument);
  Series empty;
  EXPECT_THROW(linePlot({empty}), std::invalid_argument);
  Series mismatched{"m", {0.0, 1.0}, {0.0}, {}, LineStyle::solid, Marker::none, 2, 5};
  EXPECT_THROW(linePlot({mismatched}), std::invalid_argument);
  Series nan{"n",
             {0.0, 1.0},
             {0.0, std::numeric_limits<double>::quiet_NaN()},
             {},
             LineStyle::solid,
             Marker::none,
             2,
             5};
  EXPECT_THROW(linePlot({nan}), std::invalid_argument);
  PlotConfig tiny;
  tiny.width_px = 10;
  EXPECT_THROW(linePlot(elbowSeries(), tiny), std::invalid_argument);

  EXPECT_THROW(heatMap(Grid2D{{0.0, 1.0}, {0.0, 1.0}, {1.0, 2.0, 3.0}}), std::invalid_argument);
  EXPECT_THROW(heatMap(Grid2D{{0.0, 1.0}, {1.0, 0.0}, {1.0, 2.0, 3.0, 4.0}}),
               std::invalid_argument);
  EXPECT_THROW(
      heatMap(
          Grid2D{{0.0, 1.0}, {0.0, 1.0}, {1.0, 2.0, std::numeric_limits<double>::infinity(), 4.0}}),
      std::invalid_argument);

  EXPECT_THROW(barChart({}), std::invalid_argument);
  EXPECT_THROW(barChart({{"a", {1.0}, {}}, {"b", {1.0, 2.0}, {}}}), std::invalid_argument);
  EXPECT_THROW(barChart({{"a", {1.0}, {{0.9, 0.1}}}}), std::invalid_argument);
  BarChartConfig labels;
  labels.stack_labels = {"x", "y"};
  EXPECT_THROW(barChart({{"a", {1.0}, {}}}, labels), std::invalid_argument);
}

TEST(Figures, NiceTicksAreRoundAndCoverTheRange) {
  const auto t = niceTicks(0.03, 0.97, 5);
  ASSERT_GE(t.size(), 4u);
  EXPECT_NEAR(t.front(), 0.2, 1e-12);
  EXPECT_NEAR(t[1] - t[0], 0.2, 1e-12);
  EXPECT_THROW(niceTicks(1.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
