#include "engine/report/figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace armscye {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kGridInk(225, 225, 225);

cv::Scalar bgr(const Colour& c) {
  return cv::Scalar(c.b, c.g, c.r);
}

void requireFiniteValues(const std::vector<double>& v, const std::string& what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(what + ": non-finite value at index " + std::to_string(i));
    }
  }
}

void requireLayout(const PlotConfig& c, const char* fn) {
  if (c.width_px < 200 || c.height_px < 150 || c.width_px > 8000 || c.height_px > 8000) {
    throw std::invalid_argument(std::string(fn) + ": figure size must be 200x150..8000x8000 px");
  }
  if (!(c.font_scale > 0.0 && std::isfinite(c.font_scale))) {
    throw std::invalid_argument(std::string(fn) + ": font_scale must be positive");
  }
  for (const auto& r : {c.x_range, c.y_range}) {
    if (r && !(std::isfinite(r->first) && std::isfinite(r->second) && r->first < r->second)) {
      throw std::invalid_argument(std::string(fn) +
                                  ": an axis range must be finite and increasing");
    }
  }
}

std::string formatNumber(double v, double step) {
  char buf[64];
  if (v == 0.0)
    return "0";
  if (std::abs(v) >= 1e5 || std::abs(step) < 1e-4) {
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  }
  return buf;
}

int textThickness(double scale) {
  return scale >= 0.75 ? 2 : 1;
}

cv::Size textSize(const std::string& s, double scale) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, textThickness(scale), &baseline);
}

// Text anchored by `align`: x: -1 left, 0 centre, 1 right; y: the baseline at org.y for -1,
// vertically centred on org.y for 0.
void text(cv::Mat& img, const std::string& s, cv::Point org, double scale, int align_x,
          int align_y = -1, const cv::Scalar& ink = kInk) {
  const cv::Size ts = textSize(s, scale);
  int x = org.x;
  if (align_x == 0)
    x -= ts.width / 2;
  if (align_x == 1)
    x -= ts.width;
  const int y = align_y == 0 ? org.y + ts.height / 2 : org.y;
  cv::putText(img, s, cv::Point(x, y), kFont, scale, ink, textThickness(scale), cv::LINE_AA);
}

// Vertical text (reads bottom to top) centred on `centre`.
void verticalText(cv::Mat& img, const std::string& s, cv::Point centre, double scale) {
  const cv::Size ts = textSize(s, scale);
  cv::Mat strip(ts.height + 12, ts.width + 8, img.type(), cv::Scalar(255, 255, 255));
  cv::putText(strip, s, cv::Point(4, ts.height + 4), kFont, scale, kInk, textThickness(scale),
              cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect dst(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols,
               rotated.rows);
  const cv::Rect clipped = dst & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.area() == 0)
    return;
  // Keep only the ink (min over channels), so the background under the label shows through.
  cv::Mat src =
      rotated(cv::Rect(clipped.x - dst.x, clipped.y - dst.y, clipped.width, clipped.height));
  cv::Mat roi = img(clipped);
  cv::min(roi, src, roi);
}

// Data-to-pixel map of one plot area.
struct Axes {
  cv::Rect area;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  cv::Point2d px(double x, double y) const {
    return {area.x + (x - x0) / (x1 - x0) * area.width,
            area.y + area.height - (y - y0) / (y1 - y0) * area.height};
  }
  cv::Point pt(double x, double y) const {
    const cv::Point2d p = px(x, y);
    // Clamp far-off points so integer conversion stays defined; OpenCV clips the rest.
    return {static_cast<int>(std::lround(std::clamp(p.x, -1e5, 1e5))),
            static_cast<int>(std::lround(std::clamp(p.y, -1e5, 1e5)))};
  }
};

std::pair<double, double> paddedRange(double lo, double hi, double pad = 0.05) {
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double half = std::max(0.5, 0.1 * std::abs(hi));
    return {lo - half, hi + half};
  }
  const double m = pad * (hi - lo);
  return {lo - m, hi + m};
}

// Frame, grid, ticks, axis labels and title. Without `x_ticks` the x axis has no numbers (bars).
void drawAxes(cv::Mat& img, const Axes& ax, const PlotConfig& c, bool x_ticks = true) {
  const double fs = c.font_scale;
  const auto xt = niceTicks(ax.x0, ax.x1, std::max(3, ax.area.width / 110));
  const auto yt = niceTicks(ax.y0, ax.y1, std::max(3, ax.area.height / 80));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  const int bottom = ax.area.y + ax.area.height;
  for (double t : xt) {
    if (!x_ticks)
      break;
    const int x = ax.pt(t, ax.y0).x;
    if (c.grid)
      cv::line(img, {x, ax.area.y}, {x, bottom}, kGridInk, 1);
    cv::line(img, {x, bottom}, {x, bottom + 6}, kInk, 1);
    text(img, formatNumber(t, xstep), {x, bottom + 10 + textSize("0", fs).height}, fs, 0);
  }
  int widest = 0;
  for (double t : yt) {
    const int y = ax.pt(ax.x0, t).y;
    if (c.grid)
      cv::line(img, {ax.area.x, y}, {ax.area.x + ax.area.width, y}, kGridInk, 1);
    cv::line(img, {ax.area.x - 6, y}, {ax.area.x, y}, kInk, 1);
    const std::string s = formatNumber(t, ystep);
    widest = std::max(widest, textSize(s, fs).width);
    text(img, s, {ax.area.x - 10, y}, fs, 1, 0);
  }
  cv::rectangle(img, ax.area, kInk, 1);
  const double ls = 1.15 * fs;
  if (!c.x_label.empty()) {
    text(img, c.x_label,
         {ax.area.x + ax.area.width / 2, bottom + 22 + 2 * textSize("0", ls).height}, ls, 0);
  }
  if (!c.y_label.empty()) {
    verticalText(img, c.y_label,
                 {std::max(14, ax.area.x - widest - 26), ax.area.y + ax.area.height / 2}, ls);
  }
  if (!c.title.empty()) {
    text(img, c.title, {img.cols / 2, std::max(24, ax.area.y - 18)}, 1.4 * fs, 0);
  }
}

Axes layoutAxes(const PlotConfig& c, int right_extra, std::pair<double, double> xr,
                std::pair<double, double> yr) {
  const double fs = c.font_scale;
  const int left = static_cast<int>(110 * fs / 0.6);
  const int top = c.title.empty() ? 30 : static_cast<int>(70 * fs / 0.6);
  const int bottom = static_cast<int>(80 * fs / 0.6);
  const int right = 30 + right_extra;
  Axes ax;
  ax.area = cv::Rect(left, top, std::max(40, c.width_px - left - right),
                     std::max(40, c.height_px - top - bottom));
  ax.x0 = xr.first;
  ax.x1 = xr.second;
  ax.y0 = yr.first;
  ax.y1 = yr.second;
  if (c.equal_aspect.value_or(false)) {
    // Widen the range whose pixels per unit are larger, about its centre.
    const double sx = ax.area.width / (ax.x1 - ax.x0);
    const double sy = ax.area.height / (ax.y1 - ax.y0);
    if (sx > sy) {
      const double half = 0.5 * ax.area.width / sy, mid = 0.5 * (ax.x0 + ax.x1);
      ax.x0 = mid - half;
      ax.x1 = mid + half;
    } else {
      const double half = 0.5 * ax.area.height / sx, mid = 0.5 * (ax.y0 + ax.y1);
      ax.y0 = mid - half;
      ax.y1 = mid + half;
    }
  }
  return ax;
}

void drawMarker(cv::Mat& img, cv::Point p, Marker m, int size, const cv::Scalar& ink) {
  switch (m) {
    case Marker::none:
      break;
    case Marker::circle:
      cv::circle(img, p, size, ink, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::square:
      cv::rectangle(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, ink, cv::FILLED);
      break;
    case Marker::triangle: {
      const std::array<cv::Point, 3> tri = {cv::Point(p.x, p.y - size),
                                            cv::Point(p.x - size, p.y + size),
                                            cv::Point(p.x + size, p.y + size)};
      cv::fillConvexPoly(img, tri.data(), 3, ink, cv::LINE_AA);
      break;
    }
    case Marker::cross:
      cv::line(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, ink, 2, cv::LINE_AA);
      cv::line(img, {p.x - size, p.y + size}, {p.x + size, p.y - size}, ink, 2, cv::LINE_AA);
      break;
  }
}

// Dashes of `on` px separated by `off` px along a pixel polyline, phase carried across vertices.
void dashedPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& ink,
                    int thick) {
  const double on = 12.0, off = 7.0;
  double phase = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d d = pts[i] - pts[i - 1];
    const double len = std::hypot(d.x, d.y);
    double t = 0.0;
    while (t < len) {
      const bool drawing = phase < on;
      const double step = std::min(len - t, drawing ? on - phase : on + off - phase);
      if (drawing && len > 0.0) {
        const cv::Point2d a = pts[i - 1] + d * (t / len), b = pts[i - 1] + d * ((t + step) / len);
        cv::line(img, cv::Point(cvRound(a.x), cvRound(a.y)), cv::Point(cvRound(b.x), cvRound(b.y)),
                 ink, thick, cv::LINE_AA);
      }
      t += step;
      phase += step;
      if (phase >= on + off)
        phase = 0.0;
    }
  }
}

struct LegendEntry {
  std::string label;
  cv::Scalar ink;
  LineStyle line = LineStyle::solid;
  Marker marker = Marker::none;
  bool patch = false;  // a filled box (bars) instead of a line sample
};

// Legend box in the top-right corner of the plot area.
void drawLegend(cv::Mat& img, const Axes& ax, const std::vector<LegendEntry>& entries, double fs) {
  if (entries.empty())
    return;
  const int row = textSize("Ag", fs).height + 12;
  int width = 0;
  for (const auto& e : entries)
    width = std::max(width, textSize(e.label, fs).width);
  const int w = width + 70, h = row * static_cast<int>(entries.size()) + 10;
  const cv::Rect box(ax.area.x + ax.area.width - w - 10, ax.area.y + 10, w, h);
  cv::rectangle(img, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, box, cv::Scalar(150, 150, 150), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const int y = box.y + 5 + row * static_cast<int>(i) + row / 2;
    const cv::Point a(box.x + 10, y), b(box.x + 45, y);
    if (e.patch) {
      cv::rectangle(img, {a.x, y - 7}, {b.x, y + 7}, e.ink, cv::FILLED);
    } else {
      if (e.line == LineStyle::solid)
        cv::line(img, a, b, e.ink, 2, cv::LINE_AA);
      if (e.line == LineStyle::dashed) {
        dashedPolyline(img, {cv::Point2d(a.x, a.y), cv::Point2d(b.x, b.y)}, e.ink, 2);
      }
      drawMarker(img, {(a.x + b.x) / 2, y}, e.marker, 5, e.ink);
    }
    text(img, e.label, {box.x + 55, y}, fs, -1, 0);
  }
}

void validateSeries(const std::vector<Series>& series, const char* fn, bool allow_empty_list) {
  if (series.empty() && !allow_empty_list) {
    throw std::invalid_argument(std::string(fn) + ": no series to plot");
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    const std::string name = std::string(fn) + ": series " + std::to_string(i) +
                             (s.label.empty() ? "" : " '" + s.label + "'");
    if (s.x.empty())
      throw std::invalid_argument(name + " is empty");
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument(name + " has " + std::to_string(s.x.size()) + " x values and " +
                                  std::to_string(s.y.size()) + " y values");
    }
    requireFiniteValues(s.x, name + " x");
    requireFiniteValues(s.y, name + " y");
    if (s.thickness_px < 1 || s.marker_size_px < 1) {
      throw std::invalid_argument(name + ": thickness and marker size must be >= 1 px");
    }
  }
}

cv::Mat plotSeries(const std::vector<Series>& series, const std::vector<PointAnnotation>& points,
                   const PlotConfig& c, const char* fn) {
  requireLayout(c, fn);
  validateSeries(series, fn, !points.empty());
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]);
      yhi = std::max(yhi, s.y[i]);
    }
  }
  for (const auto& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      throw std::invalid_argument(std::string(fn) + ": non-finite annotation '" + p.label + "'");
    }
    xlo = std::min(xlo, p.x);
    xhi = std::max(xhi, p.x);
    ylo = std::min(ylo, p.y);
    yhi = std::max(yhi, p.y);
  }
  const Axes ax = layoutAxes(c, 0, c.x_range.value_or(paddedRange(xlo, xhi)),
                             c.y_range.value_or(paddedRange(ylo, yhi, 0.08)));
  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));
  drawAxes(img, ax, c);

  // Data are drawn into the plot area's view, so OpenCV clips them at the frame.
  cv::Mat view = img(ax.area);
  Axes local = ax;
  local.area.x = 0;
  local.area.y = 0;
  std::vector<LegendEntry> legend;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const cv::Scalar ink = bgr(s.colour.value_or(paletteColour(k)));
    std::vector<cv::Point2d> pts;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      pts.push_back(local.px(s.x[i], s.y[i]));
    if (s.line == LineStyle::solid && pts.size() > 1) {
      std::vector<cv::Point> ipts;
      for (std::size_t i = 0; i < s.x.size(); ++i)
        ipts.push_back(local.pt(s.x[i], s.y[i]));
      cv::polylines(view, ipts, false, ink, s.thickness_px, cv::LINE_AA);
    } else if (s.line == LineStyle::dashed) {
      dashedPolyline(view, pts, ink, s.thickness_px);
    }
    if (s.marker != Marker::none) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        drawMarker(view, local.pt(s.x[i], s.y[i]), s.marker, s.marker_size_px, ink);
      }
    }
    if (!s.label.empty())
      legend.push_back({s.label, ink, s.line, s.marker, false});
  }
  for (const auto& p : points) {
    const cv::Point q = local.pt(p.x, p.y);
    drawMarker(view, q, p.marker, p.marker_size_px, bgr(p.colour));
    if (!p.label.empty()) {
      text(view, p.label, {q.x + p.marker_size_px + 4, q.y - p.marker_size_px - 4}, c.font_scale,
           -1, -1, bgr(p.colour));
    }
  }
  if (c.legend)
    drawLegend(img, ax, legend, c.font_scale);
  return img;
}

// Marching squares: contour segments of `level` in data coordinates.
std::vector<std::array<cv::Point2d, 2>> contourSegments(const Grid2D& g, double level) {
  std::vector<std::array<cv::Point2d, 2>> out;
  const std::size_t nx = g.x.size(), ny = g.y.size();
  auto v = [&](std::size_t ix, std::size_t iy) { return g.values[iy * nx + ix]; };
  for (std::size_t iy = 0; iy + 1 < ny; ++iy) {
    for (std::size_t ix = 0; ix + 1 < nx; ++ix) {
      // Corners counter-clockwise from bottom-left; crossings on the four edges.
      const std::array<cv::Point2d, 4> p = {
          cv::Point2d(g.x[ix], g.y[iy]), cv::Point2d(g.x[ix + 1], g.y[iy]),
          cv::Point2d(g.x[ix + 1], g.y[iy + 1]), cv::Point2d(g.x[ix], g.y[iy + 1])};
      const std::array<double, 4> f = {v(ix, iy), v(ix + 1, iy), v(ix + 1, iy + 1), v(ix, iy + 1)};
      std::vector<cv::Point2d> cross;
      for (int e = 0; e < 4; ++e) {
        const double a = f[e] - level, b = f[(e + 1) % 4] - level;
        if ((a < 0.0) != (b < 0.0)) {
          const double t = a / (a - b);
          cross.push_back(p[e] + (p[(e + 1) % 4] - p[e]) * t);
        }
      }
      if (cross.size() == 2) {
        out.push_back({cross[0], cross[1]});
      } else if (cross.size() == 4) {
        // Saddle: pair by the centre value.
        const double centre = 0.25 * (f[0] + f[1] + f[2] + f[3]) - level;
        const bool first_low = f[0] < level;
        if ((centre < 0.0) == first_low) {
          out.push_back({cross[0], cross[1]});
          out.push_back({cross[2], cross[3]});
        } else {
          out.push_back({cross[0], cross[3]});
          out.push_back({cross[1], cross[2]});
        }
      }
    }
  }
  return out;
}

// Interval index and fraction of `v` in the increasing `axis` (clamped to its ends).
std::pair<std::size_t, double> locate(const std::vector<double>& axis, double v) {
  if (v <= axis.front())
    return {0, 0.0};
  if (v >= axis.back())
    return {axis.size() - 2, 1.0};
  const auto it = std::upper_bound(axis.begin(), axis.end(), v);
  const std::size_t i = static_cast<std::size_t>(it - axis.begin()) - 1;
  return {i, (v - axis[i]) / (axis[i + 1] - axis[i])};
}

// Index of the cell (centred on a grid point) containing `v`.
std::size_t nearestCell(const std::vector<double>& axis, double v) {
  std::size_t i = 0;
  while (i + 1 < axis.size() && v > 0.5 * (axis[i] + axis[i + 1]))
    ++i;
  return i;
}

std::pair<double, double> cellExtent(const std::vector<double>& axis) {
  if (axis.size() == 1)
    return {axis[0] - 0.5, axis[0] + 0.5};
  return {axis.front() - 0.5 * (axis[1] - axis[0]),
          axis.back() + 0.5 * (axis.back() - axis[axis.size() - 2])};
}

}  // namespace

Colour paletteColour(std::size_t i) {
  static constexpr std::array<Colour, 10> kPalette = {{{31, 119, 180},
                                                       {255, 127, 14},
                                                       {44, 160, 44},
                                                       {214, 39, 40},
                                                       {148, 103, 189},
                                                       {140, 86, 75},
                                                       {227, 119, 194},
                                                       {127, 127, 127},
                                                       {188, 189, 34},
                                                       {23, 190, 207}}};
  return kPalette[i % kPalette.size()];
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || target < 1) {
    throw std::invalid_argument("niceTicks: need finite lo < hi and target >= 1");
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw)
      break;
  }
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int k = 0;; ++k) {
    const double t = first + k * step;
    if (t > hi + 1e-9 * step)
      break;
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

cv::Mat linePlot(const std::vector<Series>& series, const PlotConfig& config) {
  return plotSeries(series, {}, config, "linePlot");
}

cv::Mat pathPlot(const std::vector<Series>& paths, const std::vector<PointAnnotation>& points,
                 PlotConfig config) {
  if (!config.equal_aspect)
    config.equal_aspect = true;
  return plotSeries(paths, points, config, "pathPlot");
}

cv::Mat heatMap(const Grid2D& grid, const HeatMapConfig& config) {
  const PlotConfig& c = config.plot;
  requireLayout(c, "heatMap");
  const std::size_t nx = grid.x.size(), ny = grid.y.size();
  if (nx < 2 || ny < 2)
    throw std::invalid_argument("heatMap: the grid needs at least 2x2 points");
  if (grid.values.size() != nx * ny) {
    throw std::invalid_argument("heatMap: " + std::to_string(grid.values.size()) +
                                " values for a " + std::to_string(nx) + "x" + std::to_string(ny) +
                                " grid");
  }
  requireFiniteValues(grid.x, "heatMap x");
  requireFiniteValues(grid.y, "heatMap y");
  requireFiniteValues(grid.values, "heatMap values");
  for (const auto* axis : {&grid.x, &grid.y}) {
    for (std::size_t i = 1; i < axis->size(); ++i) {
      if (!((*axis)[i] > (*axis)[i - 1])) {
        throw std::invalid_argument("heatMap: grid coordinates must be strictly increasing");
      }
    }
  }
  const auto [vmin_data, vmax_data] = std::minmax_element(grid.values.begin(), grid.values.end());
  std::pair<double, double> vr =
      config.value_range.value_or(std::make_pair(*vmin_data, *vmax_data));
  if (!(std::isfinite(vr.first) && std::isfinite(vr.second) && vr.first <= vr.second)) {
    throw std::invalid_argument("heatMap: value_range must be finite and ordered");
  }
  if (vr.second - vr.first < 1e-12)
    vr = paddedRange(vr.first, vr.second, 0.0);

  const int bar_extra = static_cast<int>(120 * c.font_scale / 0.6);
  const auto xr =
      config.smooth ? std::make_pair(grid.x.front(), grid.x.back()) : cellExtent(grid.x);
  const auto yr =
      config.smooth ? std::make_pair(grid.y.front(), grid.y.back()) : cellExtent(grid.y);
  const Axes ax = layoutAxes(c, bar_extra, c.x_range.value_or(xr), c.y_range.value_or(yr));
  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));

  // Value per pixel of the plot area, mapped to 0..255 and through viridis.
  const int W = ax.area.width, H = ax.area.height;
  cv::Mat level(H, W, CV_8UC1);
  std::vector<std::pair<std::size_t, double>> cols(static_cast<std::size_t>(W));
  std::vector<std::size_t> cell_cols(static_cast<std::size_t>(W));
  for (int i = 0; i < W; ++i) {
    const double x = ax.x0 + (i + 0.5) / W * (ax.x1 - ax.x0);
    cols[static_cast<std::size_t>(i)] = locate(grid.x, x);
    cell_cols[static_cast<std::size_t>(i)] = nearestCell(grid.x, x);
  }
  for (int j = 0; j < H; ++j) {
    const double y = ax.y1 - (j + 0.5) / H * (ax.y1 - ax.y0);
    const auto [iy, fy] = locate(grid.y, y);
    const std::size_t cy = nearestCell(grid.y, y);
    auto* row = level.ptr<uchar>(j);
    for (int i = 0; i < W; ++i) {
      double v;
      if (config.smooth) {
        const auto [ix, fx] = cols[static_cast<std::size_t>(i)];
        const double v00 = grid.values[iy * nx + ix], v10 = grid.values[iy * nx + ix + 1];
        const double v01 = grid.values[(iy + 1) * nx + ix],
                     v11 = grid.values[(iy + 1) * nx + ix + 1];
        v = (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
      } else {
        v = grid.values[cy * nx + cell_cols[static_cast<std::size_t>(i)]];
      }
      const double t = std::clamp((v - vr.first) / (vr.second - vr.first), 0.0, 1.0);
      row[i] = cv::saturate_cast<uchar>(t * 255.0);
    }
  }
  cv::Mat coloured;
  cv::applyColorMap(level, coloured, cv::COLORMAP_VIRIDIS);
  coloured.copyTo(img(ax.area));

  // Contour lines, each level labelled once near the middle of its segments.
  std::vector<double> levels = config.contour_values;
  if (levels.empty() && config.contour_levels > 0) {
    for (int k = 1; k <= config.contour_levels; ++k) {
      levels.push_back(vr.first + (vr.second - vr.first) * k / (config.contour_levels + 1));
    }
  }
  requireFiniteValues(levels, "heatMap contour_values");
  cv::Mat view = img(ax.area);
  Axes local = ax;
  local.area.x = 0;
  local.area.y = 0;
  const double step = levels.size() > 1 ? std::abs(levels[1] - levels[0]) : (vr.second - vr.first);
  for (double lv : levels) {
    const auto segs = contourSegments(grid, lv);
    for (const auto& s : segs) {
      cv::line(view, local.pt(s[0].x, s[0].y), local.pt(s[1].x, s[1].y), cv::Scalar(255, 255, 255),
               1, cv::LINE_AA);
    }
    if (!segs.empty()) {
      const auto& s = segs[segs.size() / 2];
      const cv::Point p = local.pt(s[0].x, s[0].y);
      const std::string label = formatNumber(lv, step / 10.0);
      const cv::Size ts = textSize(label, 0.8 * c.font_scale);
      cv::rectangle(view, {p.x - 2, p.y - ts.height - 2}, {p.x + ts.width + 2, p.y + 3},
                    cv::Scalar(255, 255, 255), cv::FILLED);
      text(view, label, p, 0.8 * c.font_scale, -1);
    }
  }
  if (config.annotate_cells && !config.smooth) {
    for (std::size_t iy = 0; iy < ny; ++iy) {
      for (std::size_t ix = 0; ix < nx; ++ix) {
        const double v = grid.values[iy * nx + ix];
        const double t = (v - vr.first) / (vr.second - vr.first);
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%.*f", std::clamp(config.annotate_decimals, 0, 6), v);
        text(view, buf, local.pt(grid.x[ix], grid.y[iy]), c.font_scale, 0, 0,
             t > 0.6 ? cv::Scalar(20, 20, 20) : cv::Scalar(255, 255, 255));
      }
    }
  }
  PlotConfig no_grid = c;
  no_grid.grid = false;
  drawAxes(img, ax, no_grid);

  // Colour bar right of the plot.
  const cv::Rect bar(ax.area.x + ax.area.width + 20, ax.area.y, 22, ax.area.height);
  cv::Mat ramp(bar.height, 1, CV_8UC1);
  for (int j = 0; j < bar.height; ++j) {
    ramp.at<uchar>(j) = cv::saturate_cast<uchar>(255.0 * (bar.height - 1 - j) / (bar.height - 1));
  }
  cv::Mat ramp_bgr, ramp_wide;
  cv::applyColorMap(ramp, ramp_bgr, cv::COLORMAP_VIRIDIS);
  cv::resize(ramp_bgr, ramp_wide, bar.size(), 0, 0, cv::INTER_NEAREST);
  ramp_wide.copyTo(img(bar));
  cv::rectangle(img, bar, kInk, 1);
  const auto vt = niceTicks(vr.first, vr.second, 6);
  const double vstep = vt.size() > 1 ? vt[1] - vt[0] : 1.0;
  for (double t : vt) {
    const int y =
        bar.y + bar.height -
        static_cast<int>(std::lround((t - vr.first) / (vr.second - vr.first) * bar.height));
    cv::line(img, {bar.x + bar.width, y}, {bar.x + bar.width + 5, y}, kInk, 1);
    text(img, formatNumber(t, vstep), {bar.x + bar.width + 8, y}, 0.9 * c.font_scale, -1, 0);
  }
  if (!config.colour_bar_label.empty()) {
    text(img, config.colour_bar_label, {bar.x + bar.width / 2, bar.y - 8}, c.font_scale, 0);
  }
  return img;
}

cv::Mat barChart(const std::vector<Bar>& bars, const BarChartConfig& config) {
  const PlotConfig& c = config.plot;
  requireLayout(c, "barChart");
  if (bars.empty())
    throw std::invalid_argument("barChart: no bars");
  const std::size_t ns = bars.front().stack.size();
  if (!config.stack_labels.empty() && config.stack_labels.size() != ns) {
    throw std::invalid_argument("barChart: " + std::to_string(config.stack_labels.size()) +
                                " stack labels for stacks of " + std::to_string(ns));
  }
  if (!config.stack_colours.empty() && config.stack_colours.size() != ns) {
    throw std::invalid_argument("barChart: stack_colours must be empty or one per segment");
  }
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const std::string name = "barChart: bar " + std::to_string(i) + " '" + b.label + "'";
    if (b.stack.empty())
      throw std::invalid_argument(name + " has no value");
    if (b.stack.size() != ns) {
      throw std::invalid_argument(name + " has " + std::to_string(b.stack.size()) +
                                  " segments, the first bar " + std::to_string(ns));
    }
    requireFiniteValues(b.stack, name);
    if (ns > 1 && *std::min_element(b.stack.begin(), b.stack.end()) < 0.0) {
      throw std::invalid_argument(name + ": stacked segments must be >= 0");
    }
    double total = 0.0;
    for (double v : b.stack)
      total += v;
    lo = std::min(lo, total);
    hi = std::max(hi, total);
    if (b.interval) {
      const auto [a, z] = *b.interval;
      if (!(std::isfinite(a) && std::isfinite(z) && a <= z)) {
        throw std::invalid_argument(name + ": interval must be finite with low <= high");
      }
      lo = std::min(lo, a);
      hi = std::max(hi, z);
    }
  }
  if (hi - lo < 1e-12)
    hi = lo + 1.0;
  // Room above the tallest bar for its label and for the legend in the top-right corner.
  const bool has_legend = c.legend && !config.stack_labels.empty();
  const double headroom = 0.18 + (has_legend ? 0.09 * static_cast<double>(ns) : 0.0);
  const double n = static_cast<double>(bars.size());
  const Axes ax =
      layoutAxes(c, 0, c.x_range.value_or(std::make_pair(0.0, n)),
                 c.y_range.value_or(std::make_pair(lo < 0.0 ? lo - 0.1 * (hi - lo) : 0.0,
                                                   hi + headroom * (hi - lo))));
  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));
  drawAxes(img, ax, c, /*x_ticks=*/false);
  const double fs = c.font_scale;
  const int zero_y = ax.pt(0.0, 0.0).y;
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const double xc = static_cast<double>(i) + 0.5;
    const int xa = ax.pt(xc - 0.3, 0.0).x, xb = ax.pt(xc + 0.3, 0.0).x;
    double base = 0.0;
    for (std::size_t k = 0; k < ns; ++k) {
      const Colour col =
          config.stack_colours.empty() ? paletteColour(ns > 1 ? k : 0) : config.stack_colours[k];
      const int y0 = ax.pt(0.0, base).y, y1 = ax.pt(0.0, base + b.stack[k]).y;
      cv::rectangle(img, cv::Point(xa, std::min(y0, y1)), cv::Point(xb, std::max(y0, y1)), bgr(col),
                    cv::FILLED);
      cv::rectangle(img, cv::Point(xa, std::min(y0, y1)), cv::Point(xb, std::max(y0, y1)), kInk, 1);
      base += b.stack[k];
    }
    int top = ax.pt(0.0, std::max(base, 0.0)).y;
    if (b.interval) {
      const cv::Point lo_p = ax.pt(xc, b.interval->first), hi_p = ax.pt(xc, b.interval->second);
      const int cap = std::max(4, (xb - xa) / 6);
      cv::line(img, lo_p, hi_p, kInk, 2, cv::LINE_AA);
      cv::line(img, {lo_p.x - cap, lo_p.y}, {lo_p.x + cap, lo_p.y}, kInk, 2, cv::LINE_AA);
      cv::line(img, {hi_p.x - cap, hi_p.y}, {hi_p.x + cap, hi_p.y}, kInk, 2, cv::LINE_AA);
      top = std::min(top, hi_p.y);
    }
    if (config.annotate_totals) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.*f", std::clamp(config.annotate_decimals, 0, 6), base);
      text(img, buf, {(xa + xb) / 2, top - 6}, 0.9 * fs, 0);
    }
    text(img, b.label, {(xa + xb) / 2, ax.area.y + ax.area.height + 10 + textSize("0", fs).height},
         fs, 0);
  }
  cv::line(img, {ax.area.x, zero_y}, {ax.area.x + ax.area.width, zero_y}, kInk, 1);
  if (c.legend && !config.stack_labels.empty()) {
    std::vector<LegendEntry> legend;
    for (std::size_t k = 0; k < ns; ++k) {
      const Colour col = config.stack_colours.empty() ? paletteColour(k) : config.stack_colours[k];
      legend.push_back({config.stack_labels[k], bgr(col), LineStyle::none, Marker::none, true});
    }
    drawLegend(img, ax, legend, fs);
  }
  return img;
}

}  // namespace armscye
