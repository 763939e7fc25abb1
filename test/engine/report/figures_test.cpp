#include "engine/report/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "test/engine/report/golden_image.hpp"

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

// ---- Layout -----------------------------------------------------------------------------------

// Data in every corner but the bottom left: the legend goes there and covers none of it.
TEST(Figures, LegendGoesWhereItCoversNoData) {
  Series top, right;
  top.label = "along the top";
  right.label = "down the right";
  for (int i = 0; i <= 50; ++i) {
    top.x.push_back(i / 50.0);
    top.y.push_back(1.0);
    right.x.push_back(1.0);
    right.y.push_back(i / 50.0);
  }
  Series left = top;
  left.label.clear();
  left.x.assign(26, 0.0);
  left.y.clear();
  for (int i = 0; i <= 25; ++i)
    left.y.push_back(0.5 + i / 50.0);
  left.colour = paletteColour(0);
  PlotConfig cfg;
  cfg.x_range = std::make_pair(-0.05, 1.05);
  cfg.y_range = std::make_pair(-0.05, 1.05);
  cfg.legend = false;
  const cv::Mat without = linePlot({top, right, left}, cfg);
  cfg.legend = true;
  const cv::Mat with = linePlot({top, right, left}, cfg);
  save(with, "legend_placement.png");
  // Every data pixel is still there (the legend adds its own samples, hides none).
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_GE(countColour(with, paletteColour(k)), countColour(without, paletteColour(k)));
  // The legend's text sits in the lower left quarter of the plot area.
  cv::Mat ink;
  cv::inRange(with, cv::Scalar(0, 0, 0), cv::Scalar(60, 60, 60), ink);
  const cv::Rect lower_left(112, 500, 350, 145);
  EXPECT_GT(cv::countNonZero(ink(lower_left)), 100);
}

// A legend too crowded for any corner goes right of the plot area, which shrinks for it.
TEST(Figures, LegendMovesOutsideWhenEveryCornerHasData) {
  std::vector<Series> series = elbowSeries();
  Series fill;
  fill.label = "everywhere";
  for (int i = 0; i <= 100; ++i) {
    fill.x.push_back(0.05 * i);
    fill.y.push_back(i % 2 ? 0.45 : 0.15);
  }
  series.push_back(fill);
  PlotConfig cfg;
  const cv::Mat img = linePlot(series, cfg);
  save(img, "legend_outside.png");
  // The plot frame ends well before the figure's right edge: the legend box is beside it.
  cv::Mat frame_row;
  cv::inRange(img.row(400), cv::Scalar(0, 0, 0), cv::Scalar(40, 40, 40), frame_row);
  int rightmost = 0;
  for (int x = 0; x < frame_row.cols; ++x) {
    if (frame_row.at<uchar>(0, x))
      rightmost = x;
  }
  EXPECT_LT(rightmost, 850);
  EXPECT_GT(countColour(img(cv::Rect(rightmost + 1, 60, img.cols - rightmost - 1, 200)),
                        paletteColour(2)),
            10);
}

// Two elbow traces 1 mm apart near 0.2 m and a third at 1 m: on one axis the two nearly
// coincide (under a pixel apart); in panels, each on its own scale, they are far apart.
TEST(Figures, PanelsGiveEachAxisItsOwnScale) {
  auto trace = [](double base, Colour c) {
    Series s;
    s.colour = c;
    for (int i = 0; i <= 40; ++i) {
      s.x.push_back(0.1 * i);
      s.y.push_back(base);
    }
    return s;
  };
  const Colour red{220, 20, 20}, blue{20, 20, 220}, green{20, 180, 20};
  const Series a = trace(0.219, red), b = trace(0.220, blue), z = trace(1.0, green);
  auto meanRow = [](const cv::Mat& img, const Colour& c) {
    cv::Mat mask;
    cv::inRange(img, cv::Scalar(c.b - 20, c.g - 20, c.r - 20),
                cv::Scalar(c.b + 20, c.g + 20, c.r + 20), mask);
    return cv::moments(mask, true).m01 / std::max(1.0, cv::moments(mask, true).m00);
  };
  PlotConfig one;
  one.legend = false;
  // One axis: the later trace covers the earlier one almost entirely.
  const cv::Mat shared = linePlot({a, b, z}, one);
  EXPECT_LT(countColour(shared, red, 20), countColour(shared, blue, 20) / 4);
  PanelPlotConfig pc;
  pc.plot.legend = false;
  const cv::Mat panels = panelPlot({{{a, b}, "x [m]", {}, {}}, {{z}, "z [m]", {}, {}}}, pc);
  save(panels, "panels_own_scale.png");
  EXPECT_GT(std::abs(meanRow(panels, red) - meanRow(panels, blue)), 100.0);
}

TEST(Figures, CaptionIsDrawnUnderTheAxes) {
  PlotConfig cfg;
  cfg.legend = false;
  const cv::Mat plain = linePlot(elbowSeries(), cfg);
  cfg.caption =
      "A caption long enough to need two lines when it is wrapped at the width of the "
      "figure, so that the wrapping is exercised too: x is the time, y the position.";
  const cv::Mat captioned = linePlot(elbowSeries(), cfg);
  const cv::Rect bottom(0, 684, 1000, 16);
  EXPECT_EQ(countNonWhite(plain(bottom)), 0);
  EXPECT_GT(countNonWhite(captioned(bottom)), 500);
}

TEST(Figures, BadPanelAndCategoryInputsThrow) {
  EXPECT_THROW(panelPlot({}), std::invalid_argument);
  EXPECT_THROW(panelPlot({{{}, "empty", {}, {}}}), std::invalid_argument);
  Panel bad_range{elbowSeries(), "y", std::make_pair(1.0, 0.0), {}};
  EXPECT_THROW(panelPlot({bad_range}), std::invalid_argument);
  PanelPlotConfig nan_marker;
  nan_marker.x_markers.push_back({std::numeric_limits<double>::quiet_NaN(), "nan", {}});
  EXPECT_THROW(panelPlot({{elbowSeries(), "y", {}, {}}}, nan_marker), std::invalid_argument);
  const Grid2D g{{0.0, 1.0}, {0.0, 1.0}, {0.1, 0.2, 0.3, 0.4}};
  HeatMapConfig cats;
  cats.x_categories = {"a", "b", "c"};
  EXPECT_THROW(heatMap(g, cats), std::invalid_argument);
  HeatMapConfig labels;
  labels.smooth = false;
  labels.cell_labels = {"one"};
  EXPECT_THROW(heatMap(g, labels), std::invalid_argument);
}

// ---- Golden images (golden_image.hpp: tolerance, regeneration) --------------------------------

PlotConfig smallPlot(const std::string& title) {
  PlotConfig c;
  c.width_px = 480;
  c.height_px = 360;
  c.font_scale = 0.4;
  c.title = title;
  return c;
}

TEST(FiguresGolden, LinePlot) {
  PlotConfig c = smallPlot("Elbow x, true and estimated");
  c.x_label = "t [s]";
  c.y_label = "x [m]";
  c.caption = "Synthetic: a sine and a perturbed copy; the legend explains the line styles.";
  c.legend_extra = {{"grey: a legend-only entry", {120, 120, 120}, LineStyle::dotted}};
  std::vector<Series> s = elbowSeries();
  s[0].marker = Marker::circle;
  s[0].marker_size_px = 3;
  EXPECT_TRUE(golden::matchesGolden(linePlot(s, c), "figures_line_plot"));
}

TEST(FiguresGolden, PathPlotWithCrowdedAnnotations) {
  PlotConfig c = smallPlot("Paths with four labels at nearly one point");
  c.x_label = "x [m]";
  c.y_label = "y [m]";
  c.legend_position = LegendPosition::outside_right;
  c.legend_extra = {{"transition point", {70, 70, 70}, LineStyle::none, Marker::cross}};
  std::vector<Series> paths;
  std::vector<PointAnnotation> points;
  for (int k = 0; k < 4; ++k) {
    Series p;
    p.label = "path " + std::to_string(k);
    p.line = k % 2 ? LineStyle::dashed : LineStyle::solid;
    for (int i = 0; i <= 30; ++i) {
      const double t = i / 30.0;
      p.x.push_back(t * std::cos(0.4 * k));
      p.y.push_back(t * std::sin(0.4 * k));
    }
    paths.push_back(p);
    points.push_back(
        {"0.0" + std::to_string(k + 1), 0.01 * k, 0.005 * k, paletteColour(k), Marker::cross, 6});
  }
  EXPECT_TRUE(golden::matchesGolden(pathPlot(paths, points, c), "figures_path_plot"));
}

TEST(FiguresGolden, PanelPlot) {
  PanelPlotConfig pc;
  pc.plot = smallPlot("Three panels, one x axis");
  pc.plot.height_px = 480;
  pc.plot.x_label = "t [s]";
  pc.plot.caption = "Synthetic: progress, an angle and a force with two events.";
  pc.x_markers = {{1.0, "start", {110, 110, 110}}, {1.2, "elbow", {110, 110, 110}}};
  Series s, psi, f;
  s.label = "progress";
  psi.label = "psi";
  f.label = "force";
  for (int i = 0; i <= 60; ++i) {
    const double t = 0.05 * i;
    for (Series* x : {&s, &psi, &f})
      x->x.push_back(t);
    s.y.push_back(t / 3.0);
    psi.y.push_back(100.0 + 20.0 * (1.0 - std::exp(-t)));
    f.y.push_back(std::abs(std::sin(2.0 * t)));
  }
  const std::vector<Panel> panels = {
      {{s}, "s [-]", {}, {}}, {{psi}, "psi [deg]", {}, {}}, {{f}, "force [N]", {}, {}}};
  EXPECT_TRUE(golden::matchesGolden(panelPlot(panels, pc), "figures_panel_plot"));
}

TEST(FiguresGolden, HeatMapSmooth) {
  Grid2D g;
  for (int i = 0; i < 11; ++i)
    g.x.push_back(i / 10.0);
  for (int j = 0; j < 9; ++j)
    g.y.push_back(1.0 + 2.0 * j / 8.0);
  for (double y : g.y) {
    for (double x : g.x)
      g.values.push_back(std::sin(3 * x) * std::cos(y));
  }
  HeatMapConfig cfg;
  cfg.plot = smallPlot("A surface with contours");
  cfg.plot.x_label = "s [-]";
  cfg.plot.y_label = "psi [rad]";
  cfg.plot.caption = "Synthetic: sin(3 s) cos(psi), bilinear, 4 labelled contours.";
  cfg.colour_bar_label = "dl [m]";
  cfg.contour_levels = 4;
  EXPECT_TRUE(golden::matchesGolden(heatMap(g, cfg), "figures_heat_map"));
}

TEST(FiguresGolden, HeatMapCategorical) {
  HeatMapConfig cfg;
  cfg.plot = smallPlot("Categories with long names");
  cfg.plot.x_label = "garment";
  cfg.plot.y_label = "elbow angle [deg]";
  cfg.plot.grid = false;
  cfg.plot.caption = "Synthetic: names as ticks, staggered where they would touch.";
  cfg.smooth = false;
  cfg.contour_levels = 0;
  cfg.value_range = std::make_pair(0.0, 1.0);
  cfg.colour_bar_label = "rate [-]";
  cfg.x_categories = {"long_rigid_sleeve", "long_soft_sleeve", "short_sleeve", "tube"};
  cfg.y_categories = {"60", "90", "120"};
  Grid2D g{{0, 1, 2, 3}, {0, 1, 2}, {}};
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) {
      g.values.push_back((i + j) / 5.0);
      cfg.cell_labels.push_back(std::to_string(i + j) + "/5\nn = 5");
    }
  }
  EXPECT_TRUE(golden::matchesGolden(heatMap(g, cfg), "figures_heat_map_categorical"));
}

TEST(FiguresGolden, BarChart) {
  BarChartConfig cfg;
  cfg.plot = smallPlot("Failures by method");
  cfg.plot.y_label = "episodes";
  cfg.plot.caption = "Synthetic: stacked failure counts.";
  cfg.stack_labels = {"stuck at hand", "stuck at elbow", "slipped"};
  const std::vector<Bar> bars = {
      {"GMR", {1, 1, 0}, {}}, {"TP-GMM", {4, 3, 2}, {{7.0, 11.0}}}, {"inner only", {2, 0, 1}, {}}};
  EXPECT_TRUE(golden::matchesGolden(barChart(bars, cfg), "figures_bar_chart"));
}

}  // namespace
}  // namespace armscye
