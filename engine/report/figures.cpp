#include "engine/report/figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace armscye {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kCaptionInk(70, 70, 70);
const cv::Scalar kGridInk(225, 225, 225);
const cv::Scalar kWhite(255, 255, 255);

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

int lineHeight(double scale) {
  return textSize("Ag", scale).height + 8;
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

// Vertical text (reads bottom to top) centred on `centre`, shrunk to fit `max_length` px.
void verticalText(cv::Mat& img, const std::string& s, cv::Point centre, double scale,
                  int max_length = 1 << 20) {
  while (scale > 0.3 && textSize(s, scale).width > max_length)
    scale *= 0.92;
  const cv::Size ts = textSize(s, scale);
  cv::Mat strip(ts.height + 12, ts.width + 8, img.type(), kWhite);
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

// Greedy word wrap at `max_width` px.
std::vector<std::string> wrapText(const std::string& s, double scale, int max_width) {
  std::vector<std::string> lines;
  std::istringstream words(s);
  std::string word, line;
  while (words >> word) {
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && textSize(candidate, scale).width > max_width) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
  }
  if (!line.empty())
    lines.push_back(line);
  return lines;
}

double captionScale(const PlotConfig& c) {
  return 0.95 * c.font_scale;
}

std::vector<std::string> captionLines(const PlotConfig& c) {
  return wrapText(c.caption, captionScale(c), c.width_px - 24);
}

int captionHeight(const PlotConfig& c) {
  const auto lines = captionLines(c);
  return lines.empty() ? 0 : static_cast<int>(lines.size()) * lineHeight(captionScale(c)) + 8;
}

void drawCaption(cv::Mat& img, const PlotConfig& c) {
  const auto lines = captionLines(c);
  const int lh = lineHeight(captionScale(c));
  int y = img.rows - captionHeight(c) + lh - 4;
  for (const auto& l : lines) {
    text(img, l, {12, y}, captionScale(c), -1, -1, kCaptionInk);
    y += lh;
  }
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
  // The same map with the area's origin at (0, 0): for drawing into img(area).
  Axes local() const {
    Axes a = *this;
    a.area.x = 0;
    a.area.y = 0;
    return a;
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

struct Tick {
  double v = 0.0;
  std::string label;
};

// Whether adjacent labels of `ticks` at pixel positions `xs` come closer than 10 px.
bool labelsOverlap(const std::vector<Tick>& ticks, const std::vector<int>& xs, double fs) {
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    const int half_a = textSize(ticks[i - 1].label, fs).width / 2;
    const int half_b = textSize(ticks[i].label, fs).width / 2;
    if (xs[i - 1] + half_a + 10 > xs[i] - half_b)
      return true;
  }
  return false;
}

// Numeric x ticks, fewer until their labels do not overlap.
std::vector<Tick> autoXTicks(const Axes& ax, double fs) {
  for (int target = std::max(3, ax.area.width / 80);; --target) {
    std::vector<Tick> ticks;
    std::vector<int> xs;
    const auto t = niceTicks(ax.x0, ax.x1, target);
    const double step = t.size() > 1 ? t[1] - t[0] : 1.0;
    for (double v : t) {
      ticks.push_back({v, formatNumber(v, step)});
      xs.push_back(ax.pt(v, ax.y0).x);
    }
    if (target <= 1 || !labelsOverlap(ticks, xs, fs))
      return ticks;
  }
}

std::vector<Tick> autoYTicks(const Axes& ax, double fs) {
  const int target = std::max(3, ax.area.height / std::max(45, 2 * lineHeight(fs)));
  const auto t = niceTicks(ax.y0, ax.y1, target);
  const double step = t.size() > 1 ? t[1] - t[0] : 1.0;
  std::vector<Tick> ticks;
  for (double v : t)
    ticks.push_back({v, formatNumber(v, step)});
  return ticks;
}

std::vector<Tick> categoryTicks(const std::vector<double>& at,
                                const std::vector<std::string>& names) {
  std::vector<Tick> ticks;
  for (std::size_t i = 0; i < at.size(); ++i)
    ticks.push_back({at[i], names[i]});
  return ticks;
}

// Whether the x tick labels need two staggered rows.
bool needsStagger(const Axes& ax, const std::vector<Tick>& ticks, double fs) {
  std::vector<int> xs;
  for (const auto& t : ticks)
    xs.push_back(ax.pt(t.v, ax.y0).x);
  return labelsOverlap(ticks, xs, fs);
}

// Ticks, grid and labels under the plot area; `stagger` alternates two label rows.
void drawXAxis(cv::Mat& img, const Axes& ax, const std::vector<Tick>& ticks, double fs, bool grid,
               bool labels, bool stagger) {
  const int bottom = ax.area.y + ax.area.height;
  const int row = lineHeight(fs);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const int x = ax.pt(ticks[i].v, ax.y0).x;
    if (grid)
      cv::line(img, {x, ax.area.y}, {x, bottom}, kGridInk, 1);
    const int drop = stagger && i % 2 == 1 ? row : 0;
    cv::line(img, {x, bottom}, {x, bottom + 6 + drop}, kInk, 1);
    if (labels)
      text(img, ticks[i].label, {x, bottom + 10 + drop + textSize("0", fs).height}, fs, 0);
  }
}

// Ticks, grid and labels left of the plot area; returns the widest label [px].
int drawYAxis(cv::Mat& img, const Axes& ax, const std::vector<Tick>& ticks, double fs, bool grid) {
  int widest = 0;
  for (const auto& t : ticks) {
    const int y = ax.pt(ax.x0, t.v).y;
    if (grid)
      cv::line(img, {ax.area.x, y}, {ax.area.x + ax.area.width, y}, kGridInk, 1);
    cv::line(img, {ax.area.x - 6, y}, {ax.area.x, y}, kInk, 1);
    widest = std::max(widest, textSize(t.label, fs).width);
    text(img, t.label, {ax.area.x - 10, y}, fs, 1, 0);
  }
  return widest;
}

void drawYLabel(cv::Mat& img, const Axes& ax, const std::string& label, int widest, double fs) {
  if (label.empty())
    return;
  const double ls = 1.15 * fs;
  const int half = (textSize("Ag", ls).height + 12) / 2;
  verticalText(img, label,
               {std::max(half + 2, ax.area.x - widest - 16 - half), ax.area.y + ax.area.height / 2},
               ls, ax.area.height);
}

// The x label under the tick labels, the title above the plot and the caption at the bottom.
void drawLabels(cv::Mat& img, const cv::Rect& area, const PlotConfig& c, bool stagger) {
  const double fs = c.font_scale, ls = 1.15 * fs;
  const int bottom = area.y + area.height + (stagger ? lineHeight(fs) : 0);
  if (!c.x_label.empty()) {
    text(img, c.x_label, {area.x + area.width / 2, bottom + 22 + 2 * textSize("0", ls).height}, ls,
         0);
  }
  if (!c.title.empty())
    text(img, c.title, {img.cols / 2, std::max(24, area.y - 18)}, 1.4 * fs, 0);
  if (!c.stamp.empty())
    text(img, c.stamp, {8, 8 + textSize(c.stamp, fs).height}, fs, -1, -1, cv::Scalar(0, 0, 200));
  drawCaption(img, c);
}

// The plot area inside the figure's margins; `left_min` widens the left margin for long y
// tick labels, `bottom_extra` adds room under the x tick labels (a staggered row).
Axes layoutAxes(const PlotConfig& c, int right_extra, std::pair<double, double> xr,
                std::pair<double, double> yr, int bottom_extra = 0, int left_min = 0) {
  const double fs = c.font_scale;
  const int left = std::max(static_cast<int>(110 * fs / 0.6), left_min);
  const int top = c.title.empty() ? 30 : static_cast<int>(70 * fs / 0.6);
  const int bottom =
      (c.x_label.empty() ? static_cast<int>(50 * fs / 0.6) : static_cast<int>(80 * fs / 0.6)) +
      bottom_extra + captionHeight(c);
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

// A filled marker gets a white edge so that markers drawn on top of each other stay apart.
void drawMarker(cv::Mat& img, cv::Point p, Marker m, int size, const cv::Scalar& ink,
                bool edge = true) {
  auto shape = [&](int r, const cv::Scalar& col) {
    switch (m) {
      case Marker::none:
        break;
      case Marker::circle:
        cv::circle(img, p, r, col, cv::FILLED, cv::LINE_AA);
        break;
      case Marker::square:
        cv::rectangle(img, {p.x - r, p.y - r}, {p.x + r, p.y + r}, col, cv::FILLED);
        break;
      case Marker::triangle: {
        const std::array<cv::Point, 3> tri = {cv::Point(p.x, p.y - r - r / 3),
                                              cv::Point(p.x - r, p.y + r),
                                              cv::Point(p.x + r, p.y + r)};
        cv::fillConvexPoly(img, tri.data(), 3, col, cv::LINE_AA);
        break;
      }
      case Marker::diamond: {
        const int d = r + r / 3;
        const std::array<cv::Point, 4> q = {cv::Point(p.x, p.y - d), cv::Point(p.x + d, p.y),
                                            cv::Point(p.x, p.y + d), cv::Point(p.x - d, p.y)};
        cv::fillConvexPoly(img, q.data(), 4, col, cv::LINE_AA);
        break;
      }
      case Marker::cross:
        break;
    }
  };
  if (m == Marker::cross) {
    if (edge) {
      cv::line(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, kWhite, 4, cv::LINE_AA);
      cv::line(img, {p.x - size, p.y + size}, {p.x + size, p.y - size}, kWhite, 4, cv::LINE_AA);
    }
    cv::line(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, ink, 2, cv::LINE_AA);
    cv::line(img, {p.x - size, p.y + size}, {p.x + size, p.y - size}, ink, 2, cv::LINE_AA);
    return;
  }
  if (edge)
    shape(size + 2, kWhite);
  shape(size, ink);
}

// Dashes of `on` px separated by `off` px along a pixel polyline, phase carried across vertices.
void dashedPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& ink,
                    int thick, double on = 12.0, double off = 7.0) {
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

void styledPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, LineStyle style,
                    const cv::Scalar& ink, int thick) {
  if (pts.size() < 2)
    return;
  switch (style) {
    case LineStyle::solid: {
      std::vector<cv::Point> ipts;
      for (const auto& p : pts) {
        ipts.emplace_back(static_cast<int>(std::lround(std::clamp(p.x, -1e5, 1e5))),
                          static_cast<int>(std::lround(std::clamp(p.y, -1e5, 1e5))));
      }
      cv::polylines(img, ipts, false, ink, thick, cv::LINE_AA);
      break;
    }
    case LineStyle::dashed:
      dashedPolyline(img, pts, ink, thick);
      break;
    case LineStyle::dotted:
      dashedPolyline(img, pts, ink, thick, 3.0, 5.0);
      break;
    case LineStyle::none:
      break;
  }
}

// One series into `view` (the plot area); `mask` draws it wider in white for the legend's
// and the labels' placement (where the data lie).
void drawSeries(cv::Mat& view, const Axes& local, const Series& s, const cv::Scalar& ink,
                bool mask = false) {
  std::vector<cv::Point2d> pts;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    pts.push_back(local.px(s.x[i], s.y[i]) + cv::Point2d(s.x_offset_px, 0.0));
  if (s.line != LineStyle::none) {
    styledPolyline(view, pts, mask ? LineStyle::solid : s.line, ink,
                   s.thickness_px + (mask ? 6 : 0));
  }
  if (s.marker != Marker::none) {
    for (const auto& p : pts) {
      drawMarker(view, cv::Point(cvRound(p.x), cvRound(p.y)), s.marker,
                 s.marker_size_px + (mask ? 4 : 0), ink, !mask);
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

LegendEntry legendEntry(const LegendItem& item) {
  return {item.label, bgr(item.colour), item.line, item.marker, item.patch};
}

cv::Size legendSize(const std::vector<LegendEntry>& entries, double fs) {
  if (entries.empty())
    return {0, 0};
  int width = 0;
  for (const auto& e : entries)
    width = std::max(width, textSize(e.label, fs).width);
  return {width + 70, lineHeight(fs) * static_cast<int>(entries.size()) + 10};
}

void drawLegendBox(cv::Mat& img, const cv::Rect& box, const std::vector<LegendEntry>& entries,
                   double fs) {
  if (entries.empty())
    return;
  const int row = lineHeight(fs);
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, cv::Scalar(150, 150, 150), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const int y = box.y + 5 + row * static_cast<int>(i) + row / 2;
    const cv::Point a(box.x + 10, y), b(box.x + 45, y);
    if (e.patch) {
      cv::rectangle(img, {a.x, y - 7}, {b.x, y + 7}, e.ink, cv::FILLED);
    } else {
      styledPolyline(img, {cv::Point2d(a.x, a.y), cv::Point2d(b.x, b.y)}, e.line, e.ink, 2);
      drawMarker(img, {(a.x + b.x) / 2, y}, e.marker, 5, e.ink);
    }
    text(img, e.label, {box.x + 55, y}, fs, -1, 0);
  }
}

// The legend's box in a fixed inside corner of `area`.
cv::Rect cornerBox(const cv::Rect& area, cv::Size size, LegendPosition p) {
  const bool right = p == LegendPosition::top_right || p == LegendPosition::bottom_right;
  const bool top = p == LegendPosition::top_right || p == LegendPosition::top_left;
  const int x = right ? area.x + area.width - size.width - 10 : area.x + 10;
  const int y = top ? area.y + 10 : area.y + area.height - size.height - 10;
  return {x, y, size.width, size.height};
}

// Where the legend goes for `mask` (the data's pixels over `area`, 255 = data): the requested
// corner, or for `best` the free corner, or nullopt: right of the plot area.
std::optional<cv::Rect> placeLegend(LegendPosition p, const cv::Rect& area, cv::Size size,
                                    const cv::Mat& mask) {
  if (p == LegendPosition::outside_right)
    return std::nullopt;
  if (p != LegendPosition::best)
    return cornerBox(area, size, p);
  if (size.width + 20 > area.width || size.height + 20 > area.height)
    return std::nullopt;
  for (LegendPosition corner : {LegendPosition::top_right, LegendPosition::top_left,
                                LegendPosition::bottom_right, LegendPosition::bottom_left}) {
    cv::Rect box = cornerBox(area, size, corner);
    box.x -= area.x;
    box.y -= area.y;
    if (cv::countNonZero(mask(box & cv::Rect(0, 0, mask.cols, mask.rows))) == 0)
      return cornerBox(area, size, corner);
  }
  return std::nullopt;
}

// The inside corner whose legend box covers the fewest data pixels (a legend too wide to go
// beside a small figure).
cv::Rect leastCoveredCorner(const cv::Rect& area, cv::Size size, const cv::Mat& mask) {
  cv::Rect best = cornerBox(area, size, LegendPosition::top_right);
  int fewest = -1;
  for (LegendPosition corner : {LegendPosition::top_right, LegendPosition::top_left,
                                LegendPosition::bottom_right, LegendPosition::bottom_left}) {
    const cv::Rect box = cornerBox(area, size, corner);
    const cv::Rect local = cv::Rect(box.x - area.x, box.y - area.y, box.width, box.height) &
                           cv::Rect(0, 0, mask.cols, mask.rows);
    const int n = cv::countNonZero(mask(local));
    if (fewest < 0 || n < fewest) {
      fewest = n;
      best = box;
    }
  }
  return best;
}

// Whether a legend this wide may go beside the plot area: it leaves the plot 60 % of the width.
bool fitsBeside(cv::Size legend, int width_px) {
  return legend.width + 18 <= 0.4 * width_px;
}

// Beside the plot area, top aligned with `top`.
cv::Rect outsideBox(const cv::Rect& area, cv::Size size, int top) {
  return {area.x + area.width + 14, top, size.width, size.height};
}

int outsideWidth(cv::Size legend) {
  return legend.width + 18;
}

void validateSeries(const std::vector<Series>& series, const std::string& fn,
                    bool allow_empty_list) {
  if (series.empty() && !allow_empty_list) {
    throw std::invalid_argument(fn + ": no series to plot");
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    const std::string name =
        fn + ": series " + std::to_string(i) + (s.label.empty() ? "" : " '" + s.label + "'");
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

struct Bounds {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  void add(double x, double y) {
    xlo = std::min(xlo, x);
    xhi = std::max(xhi, x);
    ylo = std::min(ylo, y);
    yhi = std::max(yhi, y);
  }
  void add(const std::vector<Series>& series) {
    for (const auto& s : series) {
      for (std::size_t i = 0; i < s.x.size(); ++i)
        add(s.x[i], s.y[i]);
    }
  }
};

std::vector<LegendEntry> seriesLegend(const std::vector<Series>& series,
                                      const std::vector<LegendItem>& extra) {
  std::vector<LegendEntry> legend;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    if (!s.label.empty())
      legend.push_back({s.label, bgr(s.colour.value_or(paletteColour(k))), s.line, s.marker});
  }
  for (const auto& e : extra)
    legend.push_back(legendEntry(e));
  return legend;
}

cv::Mat seriesMask(const Axes& ax, const std::vector<Series>& series,
                   const std::vector<PointAnnotation>& points) {
  cv::Mat mask(ax.area.height, ax.area.width, CV_8UC1, cv::Scalar(0));
  const Axes local = ax.local();
  for (const auto& s : series)
    drawSeries(mask, local, s, cv::Scalar(255), true);
  for (const auto& p : points)
    drawMarker(mask, local.pt(p.x, p.y), p.marker, p.marker_size_px + 4, cv::Scalar(255), false);
  return mask;
}

// Annotation labels round their points: of 8 directions at growing distance, the first place
// inside the plot area that overlaps no other label, point or the legend, preferring places off
// the data; a label away from its point gets a leader line.
void drawAnnotations(cv::Mat& view, const Axes& local, const std::vector<PointAnnotation>& points,
                     const cv::Mat& mask, std::optional<cv::Rect> legend_local, double fs) {
  std::vector<cv::Rect> taken;
  if (legend_local)
    taken.push_back(*legend_local);
  for (const auto& p : points) {
    const cv::Point q = local.pt(p.x, p.y);
    const int r = p.marker_size_px + 2;
    taken.emplace_back(q.x - r, q.y - r, 2 * r + 1, 2 * r + 1);
    drawMarker(view, q, p.marker, p.marker_size_px, bgr(p.colour));
  }
  const cv::Rect bounds(0, 0, view.cols, view.rows);
  for (const auto& p : points) {
    if (p.label.empty())
      continue;
    const cv::Point q = local.pt(p.x, p.y);
    const cv::Size ts = textSize(p.label, fs);
    const int pad = 3;
    double best_score = std::numeric_limits<double>::infinity();
    cv::Rect best;
    for (int ring = 1; ring <= 6; ++ring) {
      const int d = p.marker_size_px + 4 + (ring - 1) * (ts.height + 8);
      const std::array<cv::Point, 8> origins = {cv::Point(q.x + d, q.y - d - ts.height),
                                                cv::Point(q.x + d, q.y + d),
                                                cv::Point(q.x - d - ts.width, q.y - d - ts.height),
                                                cv::Point(q.x - d - ts.width, q.y + d),
                                                cv::Point(q.x - ts.width / 2, q.y - d - ts.height),
                                                cv::Point(q.x - ts.width / 2, q.y + d),
                                                cv::Point(q.x + d, q.y - ts.height / 2),
                                                cv::Point(q.x - d - ts.width, q.y - ts.height / 2)};
      for (const auto& o : origins) {
        const cv::Rect rect(o.x - pad, o.y - pad, ts.width + 2 * pad, ts.height + 2 * pad);
        if ((rect & bounds) != rect)
          continue;
        bool clash = false;
        for (const auto& t : taken)
          clash = clash || (rect & t).area() > 0;
        if (clash)
          continue;
        const double score = cv::countNonZero(mask(rect)) + 400.0 * (ring - 1);
        if (score < best_score) {
          best_score = score;
          best = rect;
        }
      }
      if (best_score < 1.0)
        break;
    }
    if (!std::isfinite(best_score))  // no free place: beside the point, as before
      best = cv::Rect(q.x + p.marker_size_px + 4, q.y - p.marker_size_px - 4 - ts.height - pad,
                      ts.width + 2 * pad, ts.height + 2 * pad);
    const cv::Point centre(best.x + best.width / 2, best.y + best.height / 2);
    if (std::hypot(centre.x - q.x, centre.y - q.y) > p.marker_size_px + ts.width / 2.0 + 14)
      cv::line(view, q, centre, bgr(p.colour), 1, cv::LINE_AA);
    cv::rectangle(view, best, kWhite, cv::FILLED);
    text(view, p.label, {best.x + pad, best.y + pad + ts.height}, fs, -1, -1, bgr(p.colour));
    taken.push_back(best);
  }
}

// Labels of the x markers inside the top panel's upper edge: right of their line (left of it
// near the right edge), each in the first row where it touches no other label; image pixels.
std::vector<std::pair<const XMarker*, cv::Rect>> markerLabels(const Axes& top,
                                                              const std::vector<XMarker>& markers,
                                                              double fs) {
  const double ms = 0.85 * fs;
  std::vector<std::pair<const XMarker*, cv::Rect>> out;
  std::vector<std::vector<std::pair<int, int>>> rows;
  for (const auto& m : markers) {
    if (m.label.empty())
      continue;
    const int x = top.pt(m.x, top.y0).x;
    const cv::Size ts = textSize(m.label, ms);
    int left = x + 4;
    if (left + ts.width + 4 > top.area.x + top.area.width)
      left = std::max(top.area.x + 2, x - 4 - ts.width);
    const std::pair<int, int> span(left - 2, left + ts.width + 2);
    std::size_t r = 0;
    for (; r < rows.size(); ++r) {
      bool clash = false;
      for (const auto& o : rows[r])
        clash = clash || (span.first < o.second + 6 && o.first < span.second + 6);
      if (!clash)
        break;
    }
    if (r == rows.size())
      rows.emplace_back();
    rows[r].push_back(span);
    const int y = top.area.y + 4 + static_cast<int>(r) * (ts.height + 8);
    out.emplace_back(&m, cv::Rect(span.first, y, span.second - span.first, ts.height + 6));
  }
  return out;
}

cv::Mat plotSeries(const std::vector<Series>& series, const std::vector<PointAnnotation>& points,
                   const PlotConfig& c, const char* fn) {
  requireLayout(c, fn);
  validateSeries(series, fn, !points.empty());
  Bounds b;
  b.add(series);
  for (const auto& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      throw std::invalid_argument(std::string(fn) + ": non-finite annotation '" + p.label + "'");
    }
    b.add(p.x, p.y);
  }
  const auto xr = c.x_range.value_or(paddedRange(b.xlo, b.xhi));
  const auto yr = c.y_range.value_or(paddedRange(b.ylo, b.yhi, 0.08));
  const std::vector<LegendEntry> legend =
      c.legend ? seriesLegend(series, c.legend_extra) : std::vector<LegendEntry>{};
  const cv::Size lsz = legendSize(legend, c.font_scale);

  Axes ax = layoutAxes(c, 0, xr, yr);
  std::optional<cv::Rect> box;
  if (!legend.empty()) {
    const cv::Mat mask = seriesMask(ax, series, points);
    box = placeLegend(c.legend_position, ax.area, lsz, mask);
    if (!box && !fitsBeside(lsz, c.width_px))
      box = leastCoveredCorner(ax.area, lsz, mask);
    if (!box)
      ax = layoutAxes(c, outsideWidth(lsz), xr, yr);
  }
  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));
  const double fs = c.font_scale;
  drawXAxis(img, ax, autoXTicks(ax, fs), fs, c.grid, true, false);
  const int widest = drawYAxis(img, ax, autoYTicks(ax, fs), fs, c.grid);
  cv::rectangle(img, ax.area, kInk, 1);
  drawYLabel(img, ax, c.y_label, widest, fs);
  drawLabels(img, ax.area, c, false);

  // Data are drawn into the plot area's view, so OpenCV clips them at the frame.
  cv::Mat view = img(ax.area);
  const Axes local = ax.local();
  for (std::size_t k = 0; k < series.size(); ++k)
    drawSeries(view, local, series[k], bgr(series[k].colour.value_or(paletteColour(k))));
  std::optional<cv::Rect> box_local;
  if (box)
    box_local = cv::Rect(box->x - ax.area.x, box->y - ax.area.y, box->width, box->height);
  if (!points.empty())
    drawAnnotations(view, local, points, seriesMask(ax, series, {}), box_local, fs);
  if (!legend.empty())
    drawLegendBox(img, box.value_or(outsideBox(ax.area, lsz, ax.area.y)), legend, fs);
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

namespace {

// The shared x range and each panel's y range, with the panels and markers checked.
struct PanelRanges {
  std::pair<double, double> x;
  std::vector<std::pair<double, double>> y;
};

PanelRanges panelRanges(const std::vector<Panel>& panels, const PanelPlotConfig& config) {
  PanelRanges out;
  Bounds all;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const std::string fn = "panelPlot: panel " + std::to_string(p) +
                           (panels[p].y_label.empty() ? "" : " '" + panels[p].y_label + "'");
    validateSeries(panels[p].series, fn, false);
    const auto& r = panels[p].y_range;
    if (r && !(std::isfinite(r->first) && std::isfinite(r->second) && r->first < r->second))
      throw std::invalid_argument(fn + ": y_range must be finite and increasing");
    Bounds b;
    b.add(panels[p].series);
    all.add(b.xlo, b.ylo);
    all.add(b.xhi, b.yhi);
    out.y.push_back(r.value_or(paddedRange(b.ylo, b.yhi, 0.08)));
  }
  for (const auto& m : config.x_markers) {
    if (!std::isfinite(m.x))
      throw std::invalid_argument("panelPlot: non-finite x marker '" + m.label + "'");
  }
  out.x = config.plot.x_range.value_or(paddedRange(all.xlo, all.xhi, 0.02));
  return out;
}

// Panels: the plot area split top to bottom.
std::vector<Axes> splitPanels(const Axes& outer, const std::vector<std::pair<double, double>>& y,
                              int gap_px) {
  const int n = static_cast<int>(y.size());
  std::vector<Axes> out;
  const int h = std::max(30, (outer.area.height - gap_px * (n - 1)) / n);
  for (int p = 0; p < n; ++p) {
    Axes a = outer;
    a.area.y = outer.area.y + p * (h + gap_px);
    a.area.height = h;
    a.y0 = y[static_cast<std::size_t>(p)].first;
    a.y1 = y[static_cast<std::size_t>(p)].second;
    out.push_back(a);
  }
  return out;
}

// The panels' axes and legends: each legend inside its panel where it fits, else all beside
// their panels, so the panels keep one width.
struct PanelLayout {
  std::vector<Axes> axes;
  std::vector<std::vector<LegendEntry>> legends;
  std::vector<std::optional<cv::Rect>> boxes;
};

PanelLayout layoutPanels(const std::vector<Panel>& panels, const PanelPlotConfig& config,
                         const PanelRanges& ranges) {
  const PlotConfig& c = config.plot;
  const double fs = c.font_scale;
  PanelLayout out;
  int widest_legend = 0;
  for (const auto& p : panels) {
    out.legends.push_back(c.legend ? seriesLegend(p.series, p.legend_extra)
                                   : std::vector<LegendEntry>{});
    widest_legend = std::max(widest_legend, legendSize(out.legends.back(), fs).width);
  }
  PlotConfig no_equal = c;
  no_equal.equal_aspect = false;
  out.axes =
      splitPanels(layoutAxes(no_equal, 0, ranges.x, {0.0, 1.0}), ranges.y, config.panel_gap_px);
  out.boxes.resize(panels.size());
  bool outside = false;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    if (out.legends[p].empty())
      continue;
    cv::Mat mask = seriesMask(out.axes[p], panels[p].series, {});
    if (p == 0) {
      for (const auto& ml : markerLabels(out.axes[0], config.x_markers, fs)) {
        cv::Rect r = ml.second;
        r.x -= out.axes[0].area.x;
        r.y -= out.axes[0].area.y;
        cv::rectangle(mask, r, cv::Scalar(255), cv::FILLED);
      }
    }
    const cv::Size size = legendSize(out.legends[p], fs);
    out.boxes[p] = placeLegend(c.legend_position, out.axes[p].area, size, mask);
    if (!out.boxes[p] && !fitsBeside({widest_legend, 0}, c.width_px))
      out.boxes[p] = leastCoveredCorner(out.axes[p].area, size, mask);
    outside = outside || !out.boxes[p];
  }
  if (outside) {
    out.axes = splitPanels(layoutAxes(no_equal, widest_legend + 18, ranges.x, {0.0, 1.0}), ranges.y,
                           config.panel_gap_px);
    for (std::size_t p = 0; p < panels.size(); ++p) {
      if (!out.legends[p].empty())
        out.boxes[p] =
            outsideBox(out.axes[p].area, legendSize(out.legends[p], fs), out.axes[p].area.y);
    }
  }
  return out;
}

// One panel's axes, markers and series; x tick labels under the last panel only.
void drawPanel(cv::Mat& img, const Panel& panel, const Axes& ax, const std::vector<Tick>& xt,
               bool last, const PanelPlotConfig& config) {
  const PlotConfig& c = config.plot;
  const double fs = c.font_scale;
  drawXAxis(img, ax, xt, fs, c.grid, last, false);
  const int widest = drawYAxis(img, ax, autoYTicks(ax, fs), fs, c.grid);
  drawYLabel(img, ax, panel.y_label, widest, fs);
  cv::Mat view = img(ax.area);
  const Axes local = ax.local();
  for (const auto& m : config.x_markers) {
    const double x = local.px(m.x, ax.y0).x;
    dashedPolyline(view, {cv::Point2d(x, 0), cv::Point2d(x, view.rows)}, bgr(m.colour), 1, 5.0,
                   4.0);
  }
  for (std::size_t k = 0; k < panel.series.size(); ++k) {
    const Series& s = panel.series[k];
    drawSeries(view, local, s, bgr(s.colour.value_or(paletteColour(k))));
  }
  cv::rectangle(img, ax.area, kInk, 1);
}

}  // namespace

cv::Mat panelPlot(const std::vector<Panel>& panels, const PanelPlotConfig& config) {
  const PlotConfig& c = config.plot;
  requireLayout(c, "panelPlot");
  if (panels.empty())
    throw std::invalid_argument("panelPlot: no panels");
  if (config.panel_gap_px < 0 || config.panel_gap_px > 200)
    throw std::invalid_argument("panelPlot: panel_gap_px must be 0..200");
  const PanelRanges ranges = panelRanges(panels, config);
  const double fs = c.font_scale;
  const PanelLayout layout = layoutPanels(panels, config, ranges);
  const std::vector<Axes>& axes = layout.axes;

  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));
  const std::vector<Tick> xt = autoXTicks(axes.front(), fs);
  for (std::size_t p = 0; p < panels.size(); ++p)
    drawPanel(img, panels[p], axes[p], xt, p + 1 == panels.size(), config);
  for (const auto& [m, rect] : markerLabels(axes.front(), config.x_markers, fs)) {
    cv::rectangle(img, rect, kWhite, cv::FILLED);
    text(img, m->label, {rect.x + 2, rect.y + rect.height - 3}, 0.85 * fs, -1, -1, bgr(m->colour));
  }
  for (std::size_t p = 0; p < panels.size(); ++p) {
    if (layout.boxes[p])
      drawLegendBox(img, *layout.boxes[p], layout.legends[p], fs);
  }
  cv::Rect whole = axes.front().area;
  whole.height = axes.back().area.y + axes.back().area.height - whole.y;
  PlotConfig labels = c;
  labels.y_label.clear();
  drawLabels(img, whole, labels, false);
  return img;
}

namespace {

// The grid's shape, the categories' and labels' counts, finite and increasing coordinates.
void validateHeatMap(const Grid2D& grid, const HeatMapConfig& config) {
  const std::size_t nx = grid.x.size(), ny = grid.y.size();
  if (nx < 2 || ny < 2)
    throw std::invalid_argument("heatMap: the grid needs at least 2x2 points");
  if (grid.values.size() != nx * ny) {
    throw std::invalid_argument("heatMap: " + std::to_string(grid.values.size()) +
                                " values for a " + std::to_string(nx) + "x" + std::to_string(ny) +
                                " grid");
  }
  if (!config.x_categories.empty() && config.x_categories.size() != nx) {
    throw std::invalid_argument("heatMap: " + std::to_string(config.x_categories.size()) +
                                " x categories for " + std::to_string(nx) + " columns");
  }
  if (!config.y_categories.empty() && config.y_categories.size() != ny) {
    throw std::invalid_argument("heatMap: " + std::to_string(config.y_categories.size()) +
                                " y categories for " + std::to_string(ny) + " rows");
  }
  if (!config.cell_labels.empty() && config.cell_labels.size() != nx * ny) {
    throw std::invalid_argument("heatMap: " + std::to_string(config.cell_labels.size()) +
                                " cell labels for " + std::to_string(nx * ny) + " cells");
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
}

// The values the colours span: the configured range or the data's, padded when flat.
std::pair<double, double> heatValueRange(const Grid2D& grid, const HeatMapConfig& config) {
  const auto [vmin_data, vmax_data] = std::minmax_element(grid.values.begin(), grid.values.end());
  std::pair<double, double> vr =
      config.value_range.value_or(std::make_pair(*vmin_data, *vmax_data));
  if (!(std::isfinite(vr.first) && std::isfinite(vr.second) && vr.first <= vr.second)) {
    throw std::invalid_argument("heatMap: value_range must be finite and ordered");
  }
  if (vr.second - vr.first < 1e-12)
    vr = paddedRange(vr.first, vr.second, 0.0);
  return vr;
}

// Value per pixel of the plot area (bilinear when smooth, else its cell's), mapped to 0..255
// and through viridis.
void paintHeat(cv::Mat& img, const Axes& ax, const Grid2D& grid, const HeatMapConfig& config,
               std::pair<double, double> vr) {
  const std::size_t nx = grid.x.size();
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
}

// Contour lines in the plot area `view`, each level labelled once near the middle of its
// segments.
void drawContours(cv::Mat& view, const Axes& local, const Grid2D& grid, const HeatMapConfig& config,
                  std::pair<double, double> vr, double fs) {
  std::vector<double> levels = config.contour_values;
  if (levels.empty() && config.contour_levels > 0) {
    for (int k = 1; k <= config.contour_levels; ++k) {
      levels.push_back(vr.first + (vr.second - vr.first) * k / (config.contour_levels + 1));
    }
  }
  requireFiniteValues(levels, "heatMap contour_values");
  const double step = levels.size() > 1 ? std::abs(levels[1] - levels[0]) : (vr.second - vr.first);
  for (double lv : levels) {
    const auto segs = contourSegments(grid, lv);
    for (const auto& s : segs) {
      cv::line(view, local.pt(s[0].x, s[0].y), local.pt(s[1].x, s[1].y), kWhite, 1, cv::LINE_AA);
    }
    if (!segs.empty()) {
      const auto& s = segs[segs.size() / 2];
      const std::string label = formatNumber(lv, step / 10.0);
      const cv::Size ts = textSize(label, 0.8 * fs);
      // At the middle segment, kept inside the plot area.
      cv::Point p = local.pt(s[0].x, s[0].y);
      p.x = std::clamp(p.x, 3, std::max(3, view.cols - ts.width - 3));
      p.y = std::clamp(p.y, ts.height + 3, std::max(ts.height + 3, view.rows - 4));
      cv::rectangle(view, {p.x - 2, p.y - ts.height - 2}, {p.x + ts.width + 2, p.y + 3}, kWhite,
                    cv::FILLED);
      text(view, label, p, 0.8 * fs, -1);
    }
  }
}

// Each cell's lines (its label or value) centred in it, at the largest scale (<= the tick
// font) that fits.
void annotateCells(cv::Mat& view, const Axes& local, const Grid2D& grid,
                   const HeatMapConfig& config, std::pair<double, double> vr, double fs) {
  const std::size_t nx = grid.x.size(), ny = grid.y.size();
  const double cell_w = static_cast<double>(view.cols) / static_cast<double>(nx);
  const double cell_h = static_cast<double>(view.rows) / static_cast<double>(ny);
  std::vector<std::vector<std::string>> lines(nx * ny);
  std::size_t most_lines = 1;
  for (std::size_t i = 0; i < nx * ny; ++i) {
    std::string s;
    if (!config.cell_labels.empty()) {
      s = config.cell_labels[i];
    } else {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.*f", std::clamp(config.annotate_decimals, 0, 6),
                    grid.values[i]);
      s = buf;
    }
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);)
      lines[i].push_back(l);
    most_lines = std::max(most_lines, lines[i].size());
  }
  double scale = fs;
  auto fits = [&](double sc) {
    if (static_cast<double>(lineHeight(sc) * static_cast<int>(most_lines)) > 0.92 * cell_h)
      return false;
    for (const auto& ls : lines) {
      for (const auto& l : ls) {
        if (textSize(l, sc).width > 0.92 * cell_w)
          return false;
      }
    }
    return true;
  };
  while (scale > 0.3 && !fits(scale))
    scale *= 0.92;
  const int lh = lineHeight(scale);
  for (std::size_t iy = 0; iy < ny; ++iy) {
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const std::size_t i = iy * nx + ix;
      const double t = (grid.values[i] - vr.first) / (vr.second - vr.first);
      const cv::Scalar ink = t > 0.6 ? cv::Scalar(20, 20, 20) : kWhite;
      const cv::Point centre = local.pt(grid.x[ix], grid.y[iy]);
      const int n_lines = static_cast<int>(lines[i].size());
      for (int k = 0; k < n_lines; ++k) {
        const int y = centre.y + (2 * k - (n_lines - 1)) * lh / 2;
        text(view, lines[i][static_cast<std::size_t>(k)], {centre.x, y}, scale, 0, 0, ink);
      }
    }
  }
}

// The colour bar right of the plot, its ticks and its label (vertical).
void drawColourBar(cv::Mat& img, const Axes& ax, const HeatMapConfig& config,
                   std::pair<double, double> vr, double fs) {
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
    text(img, formatNumber(t, vstep), {bar.x + bar.width + 8, y}, 0.9 * fs, -1, 0);
  }
  if (!config.colour_bar_label.empty()) {
    int tick_w = 0;
    for (double t : vt)
      tick_w = std::max(tick_w, textSize(formatNumber(t, vstep), 0.9 * fs).width);
    verticalText(img, config.colour_bar_label,
                 {bar.x + bar.width + 8 + tick_w + 6 + lineHeight(fs) / 2, bar.y + bar.height / 2},
                 fs, bar.height);
  }
}

}  // namespace

cv::Mat heatMap(const Grid2D& grid, const HeatMapConfig& config) {
  const PlotConfig& c = config.plot;
  requireLayout(c, "heatMap");
  validateHeatMap(grid, config);
  const std::pair<double, double> vr = heatValueRange(grid, config);

  const double fs = c.font_scale;
  // Colour bar, its tick labels and its label (vertical) right of the plot.
  const int bar_extra =
      static_cast<int>(120 * fs / 0.6) + (config.colour_bar_label.empty() ? 0 : lineHeight(fs) + 4);
  const auto xr =
      config.smooth ? std::make_pair(grid.x.front(), grid.x.back()) : cellExtent(grid.x);
  const auto yr =
      config.smooth ? std::make_pair(grid.y.front(), grid.y.back()) : cellExtent(grid.y);
  // Category names set the left margin; x names that would touch go into two rows.
  int left_min = 0;
  for (const auto& name : config.y_categories)
    left_min = std::max(left_min, textSize(name, fs).width + 30 + lineHeight(1.15 * fs));
  Axes ax = layoutAxes(c, bar_extra, c.x_range.value_or(xr), c.y_range.value_or(yr), 0, left_min);
  const std::vector<Tick> xt =
      config.x_categories.empty() ? autoXTicks(ax, fs) : categoryTicks(grid.x, config.x_categories);
  const bool stagger = !config.x_categories.empty() && needsStagger(ax, xt, fs);
  if (stagger) {
    ax = layoutAxes(c, bar_extra, c.x_range.value_or(xr), c.y_range.value_or(yr), lineHeight(fs),
                    left_min);
  }
  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));

  // The colours, the contours and the cells' labels, in the plot area.
  paintHeat(img, ax, grid, config, vr);
  cv::Mat view = img(ax.area);
  const Axes local = ax.local();
  drawContours(view, local, grid, config, vr, fs);
  if ((config.annotate_cells || !config.cell_labels.empty()) && !config.smooth)
    annotateCells(view, local, grid, config, vr, fs);

  // Axes, labels and the colour bar.
  drawXAxis(img, ax, xt, fs, false, true, stagger);
  const std::vector<Tick> yt =
      config.y_categories.empty() ? autoYTicks(ax, fs) : categoryTicks(grid.y, config.y_categories);
  const int widest = drawYAxis(img, ax, yt, fs, false);
  cv::rectangle(img, ax.area, kInk, 1);
  drawYLabel(img, ax, c.y_label, widest, fs);
  drawLabels(img, ax.area, c, stagger);
  drawColourBar(img, ax, config, vr, fs);
  return img;
}

namespace {

// The bars checked; the value range their totals and intervals span (never empty).
std::pair<double, double> barValueRange(const std::vector<Bar>& bars,
                                        const BarChartConfig& config) {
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
  return {lo, hi};
}

std::vector<LegendEntry> barLegend(const BarChartConfig& config) {
  const PlotConfig& c = config.plot;
  std::vector<LegendEntry> legend;
  if (c.legend) {
    for (std::size_t k = 0; k < config.stack_labels.size(); ++k) {
      const Colour col = config.stack_colours.empty() ? paletteColour(k) : config.stack_colours[k];
      legend.push_back({config.stack_labels[k], bgr(col), LineStyle::none, Marker::none, true});
    }
    for (const auto& e : c.legend_extra)
      legend.push_back(legendEntry(e));
  }
  return legend;
}

// The bars' pixels (with their error bars and totals), as a mask of the plot area, for the
// legend's placement.
cv::Mat barMask(const std::vector<Bar>& bars, const Axes& ax, double fs) {
  cv::Mat mask(ax.area.height, ax.area.width, CV_8UC1, cv::Scalar(0));
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const double xc = static_cast<double>(i) + 0.5;
    double total = 0.0;
    for (double v : b.stack)
      total += v;
    double top = std::max(total, 0.0), bottom = std::min(total, 0.0);
    if (b.interval) {
      top = std::max(top, b.interval->second);
      bottom = std::min(bottom, b.interval->first);
    }
    const int xa = ax.pt(xc - 0.3, 0.0).x, xb = ax.pt(xc + 0.3, 0.0).x;
    const int top_px = ax.pt(0.0, top).y - lineHeight(0.9 * fs) - 6;
    const int bottom_px = ax.pt(0.0, bottom).y;
    cv::rectangle(mask, cv::Point(xa - ax.area.x - 4, top_px - ax.area.y),
                  cv::Point(xb - ax.area.x + 4, bottom_px - ax.area.y), cv::Scalar(255),
                  cv::FILLED);
  }
  return mask;
}

// The axes for `right_extra` pixels beside the plot, and whether the bar names need two rows.
std::pair<Axes, bool> barLayout(const PlotConfig& c, int right_extra, std::pair<double, double> xr,
                                std::pair<double, double> yr, const std::vector<Tick>& names) {
  Axes ax = layoutAxes(c, right_extra, xr, yr);
  const bool st = needsStagger(ax, names, c.font_scale);
  if (st)
    ax = layoutAxes(c, right_extra, xr, yr, lineHeight(c.font_scale));
  return std::make_pair(ax, st);
}

// Bar i: its stacked segments, its error bar and its total above.
void drawBar(cv::Mat& img, const Axes& ax, const Bar& b, std::size_t i,
             const BarChartConfig& config) {
  const double fs = config.plot.font_scale;
  const std::size_t ns = b.stack.size();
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
}

}  // namespace

cv::Mat barChart(const std::vector<Bar>& bars, const BarChartConfig& config) {
  const PlotConfig& c = config.plot;
  requireLayout(c, "barChart");
  if (bars.empty())
    throw std::invalid_argument("barChart: no bars");
  const auto [lo, hi] = barValueRange(bars, config);
  const double fs = c.font_scale;
  const double n = static_cast<double>(bars.size());
  const auto xr = c.x_range.value_or(std::make_pair(0.0, n));
  // Room above the tallest bar for its total.
  const auto yr = c.y_range.value_or(
      std::make_pair(lo < 0.0 ? lo - 0.1 * (hi - lo) : 0.0, hi + 0.15 * (hi - lo)));
  const std::vector<LegendEntry> legend = barLegend(config);
  const cv::Size lsz = legendSize(legend, fs);
  std::vector<Tick> names;
  for (std::size_t i = 0; i < bars.size(); ++i)
    names.push_back({static_cast<double>(i) + 0.5, bars[i].label});

  auto [ax, stagger] = barLayout(c, 0, xr, yr, names);
  std::optional<cv::Rect> box;
  if (!legend.empty()) {
    const cv::Mat mask = barMask(bars, ax, fs);
    box = placeLegend(c.legend_position, ax.area, lsz, mask);
    if (!box && !fitsBeside(lsz, c.width_px))
      box = leastCoveredCorner(ax.area, lsz, mask);
    if (!box)
      std::tie(ax, stagger) = barLayout(c, outsideWidth(lsz), xr, yr, names);
  }
  cv::Mat img(c.height_px, c.width_px, CV_8UC3, bgr(c.background));
  const int widest = drawYAxis(img, ax, autoYTicks(ax, fs), fs, c.grid);
  cv::rectangle(img, ax.area, kInk, 1);
  drawYLabel(img, ax, c.y_label, widest, fs);
  drawLabels(img, ax.area, c, stagger);
  drawXAxis(img, ax, names, fs, false, true, stagger);
  const int zero_y = ax.pt(0.0, 0.0).y;
  for (std::size_t i = 0; i < bars.size(); ++i)
    drawBar(img, ax, bars[i], i, config);
  cv::line(img, {ax.area.x, zero_y}, {ax.area.x + ax.area.width, zero_y}, kInk, 1);
  if (!legend.empty())
    drawLegendBox(img, box.value_or(outsideBox(ax.area, lsz, ax.area.y)), legend, fs);
  return img;
}

}  // namespace armscye
