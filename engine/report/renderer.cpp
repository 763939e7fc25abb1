#include "engine/report/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "engine/io/csv_table.hpp"
#include "engine/report/image_codecs.hpp"

namespace armscye {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

void requireFinite(const Vector3d& v, const char* what) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string("renderScene: non-finite ") + what);
  }
}

void requirePositive(double v, const char* what) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw std::invalid_argument(std::string("renderScene: ") + what +
                                " must be positive and finite, got " + std::to_string(v));
  }
}

void requireFinitePose(const Eigen::Isometry3d& T, const char* what) {
  if (!T.matrix().allFinite()) {
    throw std::invalid_argument(std::string("renderScene: non-finite pose of a ") + what);
  }
}

// A primitive's surface in its own frame: outward normals, outward (counter-clockwise) winding.
struct UnitSurface {
  std::vector<Vector3d> p;
  std::vector<Vector3d> n;
  std::vector<std::array<int, 3>> tri;

  // Adds a triangle, flipping it if needed so its winding agrees with the vertex normals.
  void add(int a, int b, int c) {
    const Vector3d face = (p[b] - p[a]).cross(p[c] - p[a]);
    if (face.squaredNorm() < 1e-24)
      return;  // pole triangles of zero area
    if (face.dot(n[a] + n[b] + n[c]) < 0.0)
      std::swap(b, c);
    tri.push_back({a, b, c});
  }
};

// Unit sphere, `seg` points round the equator, seg/2 bands.
UnitSurface unitSphere(int seg) {
  UnitSurface s;
  const int bands = std::max(3, seg / 2);
  for (int i = 0; i <= bands; ++i) {
    const double th = std::numbers::pi * i / bands;
    for (int j = 0; j < seg; ++j) {
      const double ph = 2.0 * std::numbers::pi * j / seg;
      const Vector3d v(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      s.p.push_back(v);
      s.n.push_back(v);
    }
  }
  for (int i = 0; i < bands; ++i) {
    for (int j = 0; j < seg; ++j) {
      const int a = i * seg + j, b = i * seg + (j + 1) % seg;
      const int c = a + seg, d = b + seg;
      s.add(a, c, b);
      s.add(b, c, d);
    }
  }
  return s;
}

// Unit cylinder: radius 1, z in [-0.5, 0.5]; caps optional (capsules use spheres instead).
UnitSurface unitCylinder(int seg, bool caps) {
  UnitSurface s;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < seg; ++j) {
      const double ph = 2.0 * std::numbers::pi * j / seg;
      s.p.emplace_back(std::cos(ph), std::sin(ph), k == 0 ? -0.5 : 0.5);
      s.n.emplace_back(std::cos(ph), std::sin(ph), 0.0);
    }
  }
  for (int j = 0; j < seg; ++j) {
    const int a = j, b = (j + 1) % seg;
    s.add(a, b, a + seg);
    s.add(b, b + seg, a + seg);
  }
  if (caps) {
    for (int k = 0; k < 2; ++k) {
      const double z = k == 0 ? -0.5 : 0.5;
      const int centre = static_cast<int>(s.p.size());
      s.p.emplace_back(0.0, 0.0, z);
      s.n.emplace_back(0.0, 0.0, 2.0 * z);
      for (int j = 0; j < seg; ++j) {
        const double ph = 2.0 * std::numbers::pi * j / seg;
        s.p.emplace_back(std::cos(ph), std::sin(ph), z);
        s.n.emplace_back(0.0, 0.0, 2.0 * z);
      }
      for (int j = 0; j < seg; ++j)
        s.add(centre, centre + 1 + j, centre + 1 + (j + 1) % seg);
    }
  }
  return s;
}

// Unit cube [-0.5, 0.5]^3 with flat face normals.
UnitSurface unitBox() {
  UnitSurface s;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = static_cast<int>(s.p.size());
      for (int k = 0; k < 4; ++k) {
        Vector3d p = Vector3d::Zero();
        p[axis] = 0.5 * sign;
        p[u] = (k == 1 || k == 2) ? 0.5 : -0.5;
        p[v] = (k >= 2) ? 0.5 : -0.5;
        Vector3d n = Vector3d::Zero();
        n[axis] = sign;
        s.p.push_back(p);
        s.n.push_back(n);
      }
      s.add(base, base + 1, base + 2);
      s.add(base, base + 2, base + 3);
    }
  }
  return s;
}

struct ShadedVertex {
  float x = 0, y = 0, key = 0;  // pixel coordinates and depth key (smaller = nearer)
  Vector3f bgr = Vector3f::Zero();
  bool valid = false;
};

// Camera, z-buffer and colour buffer at the (supersampled) working resolution.
class Rasteriser {
 public:
  Rasteriser(const Camera& cam, const RenderConfig& cfg, int ss)
      : cfg_(cfg), w_(cfg.width_px * ss), h_(cfg.height_px * ss) {
    const Vector3d z_C = cam.W_eye - cam.W_target;
    if (!(z_C.norm() > 1e-9))
      throw std::invalid_argument("renderScene: camera eye equals target");
    const Vector3d zc = z_C.normalized();
    const Vector3d xc = cam.W_up.cross(zc);
    if (!(xc.norm() > 1e-9)) {
      throw std::invalid_argument("renderScene: camera up is parallel to the viewing direction");
    }
    R_CW_.row(0) = xc.normalized().transpose();
    R_CW_.row(2) = zc.transpose();
    R_CW_.row(1) = zc.cross(xc.normalized()).transpose();
    W_eye_ = cam.W_eye;
    persp_ = cam.projection == Projection::perspective;
    near_ = cam.near_m;
    if (persp_) {
      requirePositive(cam.vertical_fov_rad, "camera vertical_fov_rad");
      if (cam.vertical_fov_rad >= std::numbers::pi) {
        throw std::invalid_argument("renderScene: camera vertical_fov_rad must be below pi");
      }
      scale_ = 0.5 * h_ / std::tan(0.5 * cam.vertical_fov_rad);
    } else {
      requirePositive(cam.ortho_height_m, "camera ortho_height_m");
      scale_ = h_ / cam.ortho_height_m;
    }
    light_C_ = cfg.light_dir_C.normalized();
    depth_.assign(static_cast<std::size_t>(w_) * h_, std::numeric_limits<float>::infinity());
    image_ =
        cv::Mat(h_, w_, CV_8UC3, cv::Scalar(cfg.background.b, cfg.background.g, cfg.background.r));
  }

  Vector3d toCamera(const Vector3d& W_p) const { return R_CW_ * (W_p - W_eye_); }
  Vector3d dirToCamera(const Vector3d& W_d) const { return R_CW_ * W_d; }

  // Projects a camera-frame point; invalid behind the near plane.
  ShadedVertex project(const Vector3d& p_C, double depth_bias = 0.0) const {
    ShadedVertex v;
    const double d = -p_C.z();
    if (d < near_)
      return v;
    const double db = std::max(d - depth_bias, 0.5 * near_);
    const double s = persp_ ? scale_ / d : scale_;
    v.x = static_cast<float>(0.5 * w_ + s * p_C.x());
    v.y = static_cast<float>(0.5 * h_ - s * p_C.y());
    v.key = static_cast<float>(persp_ ? -1.0 / db : db);  // both linear in screen space
    v.valid = true;
    return v;
  }

  // Whether a camera-frame face with normal `n_C` through `p_C` faces the camera.
  bool facesCamera(const Vector3d& n_C, const Vector3d& p_C) const {
    return persp_ ? n_C.dot(-p_C) > 0.0 : n_C.z() > 0.0;
  }

  Vector3f shade(const Colour& c, const Vector3d& n_C, double factor) const {
    const double lambert = std::max(0.0, n_C.normalized().dot(light_C_));
    const double k = factor * (cfg_.ambient + cfg_.diffuse * lambert);
    return Vector3f(static_cast<float>(std::min(255.0, c.b * k)),
                    static_cast<float>(std::min(255.0, c.g * k)),
                    static_cast<float>(std::min(255.0, c.r * k)));
  }

  // Draws one triangle with a depth test; colours interpolated by barycentric weights.
  void triangle(const ShadedVertex& a, const ShadedVertex& b, const ShadedVertex& c) {
    if (!a.valid || !b.valid || !c.valid)
      return;
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (!(std::abs(area) > 1e-12f))
      return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    if (x0 > x1 || y0 > y1)
      return;
    const float inv = 1.0f / area;
    // Edge function of vertex i's opposite edge, normalised so the weights sum to one.
    auto edge = [inv](const ShadedVertex& p, const ShadedVertex& q, float& A, float& B, float& C) {
      A = (p.y - q.y) * inv;
      B = (q.x - p.x) * inv;
      C = (p.x * q.y - p.y * q.x) * inv;
    };
    float A0, B0, C0, A1, B1, C1, A2, B2, C2;
    edge(b, c, A0, B0, C0);
    edge(c, a, A1, B1, C1);
    edge(a, b, A2, B2, C2);
    for (int y = y0; y <= y1; ++y) {
      const float py = static_cast<float>(y) + 0.5f;
      float* drow = depth_.data() + static_cast<std::size_t>(y) * w_;
      auto* irow = image_.ptr<cv::Vec3b>(y);
      for (int x = x0; x <= x1; ++x) {
        const float px = static_cast<float>(x) + 0.5f;
        const float w0 = A0 * px + B0 * py + C0;
        const float w1 = A1 * px + B1 * py + C1;
        const float w2 = A2 * px + B2 * py + C2;
        if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f)
          continue;
        const float key = w0 * a.key + w1 * b.key + w2 * c.key;
        if (!(key < drow[x]))
          continue;
        Vector3f col = w0 * a.bgr + w1 * b.bgr + w2 * c.bgr;
        if (alpha_ < 1.0f) {  // see-through: blend, leave the depth to what is behind
          const cv::Vec3b& old = irow[x];
          col = alpha_ * col + (1.0f - alpha_) * Vector3f(old[0], old[1], old[2]);
        } else {
          drow[x] = key;
        }
        irow[x] = cv::Vec3b(cv::saturate_cast<uchar>(col.x()), cv::saturate_cast<uchar>(col.y()),
                            cv::saturate_cast<uchar>(col.z()));
      }
    }
  }

  // A closed surface placed by (R, t) with per-axis scale, one-sided (back faces culled).
  void surface(const UnitSurface& s, const Eigen::Matrix3d& R_WS, const Vector3d& W_t,
               const Vector3d& scale, const Colour& colour) {
    verts_.resize(s.p.size());
    pos_C_.resize(s.p.size());
    const Eigen::Matrix3d R_CS = R_CW_ * R_WS;
    const Vector3d inv_scale = scale.cwiseInverse();
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      pos_C_[i] = toCamera(R_WS * s.p[i].cwiseProduct(scale) + W_t);
      verts_[i] = project(pos_C_[i]);
      // Normals transform with the inverse scale (a squashed sphere stays lit right).
      verts_[i].bgr = shade(colour, R_CS * s.n[i].cwiseProduct(inv_scale), 1.0);
    }
    for (const auto& t : s.tri) {
      const Vector3d n = (pos_C_[t[1]] - pos_C_[t[0]]).cross(pos_C_[t[2]] - pos_C_[t[0]]);
      if (!facesCamera(n, pos_C_[t[0]]))
        continue;
      triangle(verts_[t[0]], verts_[t[1]], verts_[t[2]]);
    }
  }

  void mesh(const SceneMesh& m) {
    const std::size_t nv = m.W_vertices.size();
    if (!m.vertex_colours.empty() && m.vertex_colours.size() != nv) {
      throw std::invalid_argument("renderScene: mesh has " +
                                  std::to_string(m.vertex_colours.size()) + " vertex colours for " +
                                  std::to_string(nv) + " vertices");
    }
    if (!m.triangle_colours.empty() && m.triangle_colours.size() != m.triangles.size()) {
      throw std::invalid_argument(
          "renderScene: mesh has " + std::to_string(m.triangle_colours.size()) +
          " triangle colours for " + std::to_string(m.triangles.size()) + " triangles");
    }
    pos_C_.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      requireFinite(m.W_vertices[i], "mesh vertex");
      pos_C_[i] = toCamera(m.W_vertices[i]);
    }
    for (const auto& t : m.triangles) {
      for (int k : t) {
        if (k < 0 || static_cast<std::size_t>(k) >= nv) {
          throw std::invalid_argument("renderScene: mesh triangle index " + std::to_string(k) +
                                      " out of range (" + std::to_string(nv) + " vertices)");
        }
      }
    }
    // Area-weighted vertex normals in the camera frame, from the winding.
    normals_.assign(nv, Vector3d::Zero());
    if (m.smooth) {
      for (const auto& t : m.triangles) {
        const Vector3d n = (pos_C_[t[1]] - pos_C_[t[0]]).cross(pos_C_[t[2]] - pos_C_[t[0]]);
        for (int k : t)
          normals_[k] += n;
      }
    }
    const bool per_vertex = !m.vertex_colours.empty();
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const auto& t = m.triangles[f];
      const Vector3d face = (pos_C_[t[1]] - pos_C_[t[0]]).cross(pos_C_[t[2]] - pos_C_[t[0]]);
      double sign = 1.0, factor = 1.0;
      if (!facesCamera(face, pos_C_[t[0]])) {
        if (!m.two_sided)
          continue;
        sign = -1.0;  // the back side: light the other way and darken
        factor = cfg_.back_face_factor;
      }
      ShadedVertex v[3];
      for (int k = 0; k < 3; ++k) {
        v[k] = project(pos_C_[t[k]]);
        const Colour& c = per_vertex                    ? m.vertex_colours[t[k]]
                          : !m.triangle_colours.empty() ? m.triangle_colours[f]
                                                        : m.colour;
        const Vector3d& n = m.smooth && normals_[t[k]].squaredNorm() > 0.0 ? normals_[t[k]] : face;
        v[k].bgr = shade(c, sign * n, factor);
      }
      triangle(v[0], v[1], v[2]);
    }
  }

  // Filled disk of radius r [px] with an optional depth test against `key`.
  void dot(int cx, int cy, int r, float key, bool test, const cv::Vec3b& bgr) {
    for (int dy = -r; dy <= r; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= h_)
        continue;
      auto* irow = image_.ptr<cv::Vec3b>(y);
      const float* drow = depth_.data() + static_cast<std::size_t>(y) * w_;
      for (int dx = -r; dx <= r; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= w_ || dx * dx + dy * dy > r * r)
          continue;
        if (test && !(key <= drow[x]))
          continue;
        irow[x] = bgr;
      }
    }
  }

  void polyline(const ScenePolyline& line, int ss) {
    const std::size_t n = line.W_points.size();
    if (line.thickness_px < 1) {
      throw std::invalid_argument("renderScene: polyline thickness_px must be >= 1");
    }
    const cv::Vec3b bgr(line.colour.b, line.colour.g, line.colour.r);
    const int r = std::max(0, (line.thickness_px * ss - 1) / 2);
    std::vector<ShadedVertex> pts(n);
    for (std::size_t i = 0; i < n; ++i) {
      requireFinite(line.W_points[i], "polyline point");
      pts[i] = project(toCamera(line.W_points[i]), line.depth_bias_m);
    }
    const std::size_t segments = line.closed && n > 2 ? n : (n > 0 ? n - 1 : 0);
    for (std::size_t i = 0; i < segments; ++i) {
      const ShadedVertex& a = pts[i];
      const ShadedVertex& b = pts[(i + 1) % n];
      if (!a.valid || !b.valid)
        continue;
      const float dx = b.x - a.x, dy = b.y - a.y;
      const int steps =
          std::max(1, static_cast<int>(std::ceil(std::max(std::abs(dx), std::abs(dy)))));
      for (int k = 0; k <= steps; ++k) {
        const float t = static_cast<float>(k) / static_cast<float>(steps);
        const int x = static_cast<int>(std::floor(a.x + t * dx));
        const int y = static_cast<int>(std::floor(a.y + t * dy));
        dot(x, y, r, a.key + t * (b.key - a.key), !line.on_top, bgr);
      }
    }
    if (line.marker_radius_px > 0) {
      for (const auto& p : pts) {
        if (!p.valid)
          continue;
        dot(static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)),
            line.marker_radius_px * ss, p.key, !line.on_top, bgr);
      }
    }
  }

  cv::Mat& image() { return image_; }
  /// Opacity of the shapes drawn next (1: opaque, writes depth).
  void setAlpha(double a) { alpha_ = static_cast<float>(a); }

 private:
  float alpha_ = 1.0f;
  const RenderConfig& cfg_;
  int w_, h_;
  Eigen::Matrix3d R_CW_;
  Vector3d W_eye_;
  Vector3d light_C_;
  bool persp_ = true;
  double near_ = 0.05;
  double scale_ = 1.0;
  std::vector<float> depth_;
  cv::Mat image_;
  // Scratch reused across shapes.
  std::vector<ShadedVertex> verts_;
  std::vector<Vector3d> pos_C_;
  std::vector<Vector3d> normals_;
};

// Rotation whose z axis is `axis` (unit), deterministic choice of x.
Eigen::Matrix3d frameAlong(const Vector3d& axis) {
  const Vector3d ref = std::abs(axis.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d x = ref.cross(axis).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = axis.cross(x);
  R.col(2) = axis;
  return R;
}

std::string formatFixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

// The legend block in the bottom-left corner: a line sample or a dot, then the label.
void drawOverlayLegend(cv::Mat& image, const std::vector<OverlayLegendItem>& items,
                       double font_scale) {
  if (items.empty())
    return;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thick = font_scale >= 0.8 ? 2 : 1;
  int baseline = 0;
  const int line_h =
      cv::getTextSize("Ag", font, font_scale, thick, &baseline).height + baseline + 6;
  int width = 0;
  for (const auto& it : items)
    width = std::max(width, cv::getTextSize(it.label, font, font_scale, thick, &baseline).width);
  const int sample = 30;
  const int h = line_h * static_cast<int>(items.size()) + 8;
  const cv::Rect panel = cv::Rect(8, image.rows - h - 8, width + sample + 28, h) &
                         cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat roi = image(panel);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(roi, 0.3, white, 0.7, 0.0, roi);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const int y = image.rows - h - 8 + 4 + line_h * static_cast<int>(i) + line_h / 2;
    const cv::Scalar ink(items[i].colour.b, items[i].colour.g, items[i].colour.r);
    if (items[i].line) {
      cv::line(image, {16, y}, {16 + sample, y}, ink, 3, cv::LINE_AA);
    } else {
      cv::circle(image, {16 + sample / 2, y}, 6, ink, cv::FILLED, cv::LINE_AA);
    }
    const cv::Size ts = cv::getTextSize(items[i].label, font, font_scale, thick, &baseline);
    cv::putText(image, items[i].label, {24 + sample, y + ts.height / 2}, font, font_scale,
                cv::Scalar(20, 20, 20), thick, cv::LINE_AA);
  }
}

}  // namespace

Camera presetCamera(CameraPreset preset, const Eigen::Vector3d& W_target, double extent_m,
                    Projection projection, double distance_m) {
  requireFinite(W_target, "camera target");
  requirePositive(extent_m, "camera extent_m");
  requirePositive(distance_m, "camera distance_m");
  Camera cam;
  cam.projection = projection;
  cam.W_target = W_target;
  cam.ortho_height_m = extent_m;
  cam.vertical_fov_rad = 2.0 * std::atan(0.5 * extent_m / distance_m);
  switch (preset) {
    case CameraPreset::front:
      cam.W_eye = W_target + distance_m * Vector3d::UnitX();
      cam.W_up = Vector3d::UnitZ();
      break;
    case CameraPreset::side:
      cam.W_eye = W_target - distance_m * Vector3d::UnitY();
      cam.W_up = Vector3d::UnitZ();
      break;
    case CameraPreset::top:
      cam.W_eye = W_target + distance_m * Vector3d::UnitZ();
      cam.W_up = Vector3d::UnitX();
      break;
  }
  return cam;
}

Camera armPlaneCamera(const ArmPosture& posture, double extent_m, Projection projection,
                      const Eigen::Vector3d& normal_hint, double distance_m) {
  requireFinite(posture.p_s, "shoulder");
  requireFinite(posture.p_e, "elbow");
  requireFinite(posture.p_h, "hand");
  Camera cam = presetCamera(CameraPreset::front, (posture.p_s + posture.p_e + posture.p_h) / 3.0,
                            extent_m, projection, distance_m);
  const Vector3d n = armPlaneNormal(posture, normal_hint);
  Vector3d up = Vector3d::UnitZ() - Vector3d::UnitZ().dot(n) * n;
  if (up.norm() < 1e-6) {
    up = (posture.p_s - posture.p_e) - (posture.p_s - posture.p_e).dot(n) * n;
  }
  if (up.norm() < 1e-9)
    up = n.unitOrthogonal();
  cam.W_eye = cam.W_target + distance_m * n;
  cam.W_up = up.normalized();
  return cam;
}

void drawOverlay(cv::Mat& image, const SceneOverlay& overlay, double font_scale) {
  std::vector<std::string> lines;
  if (overlay.time_s)
    lines.push_back("t = " + formatFixed(*overlay.time_s, 2) + " s");
  if (overlay.progress)
    lines.push_back("s = " + formatFixed(*overlay.progress, 3));
  if (overlay.psi_rad) {
    lines.push_back("psi = " + formatFixed(*overlay.psi_rad * 180.0 / std::numbers::pi, 1) +
                    " deg");
  }
  if (!overlay.outcome.empty())
    lines.push_back(overlay.outcome);
  for (const auto& l : overlay.extra_lines)
    lines.push_back(l);
  if (image.empty())
    return;
  drawOverlayLegend(image, overlay.legend, font_scale);
  if (lines.empty())
    return;

  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thick = font_scale >= 0.8 ? 2 : 1;
  int baseline = 0;
  const int line_h =
      cv::getTextSize("Ag", font, font_scale, thick, &baseline).height + baseline + 6;
  int width = 0;
  for (const auto& l : lines)
    width = std::max(width, cv::getTextSize(l, font, font_scale, thick, &baseline).width);
  // Semi-opaque panel so the text reads over any scene.
  const cv::Rect panel = cv::Rect(8, 8, width + 16, line_h * static_cast<int>(lines.size()) + 8) &
                         cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat roi = image(panel);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(roi, 0.3, white, 0.7, 0.0, roi);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const cv::Point org(16, 8 + line_h * static_cast<int>(i + 1) - baseline);
    cv::putText(image, lines[i], org, font, font_scale, cv::Scalar(20, 20, 20), thick, cv::LINE_AA);
  }
}

namespace {

void checkRenderInputs(const Camera& camera, const RenderConfig& config) {
  if (config.width_px < 8 || config.height_px < 8 || config.width_px > 16384 ||
      config.height_px > 16384) {
    throw std::invalid_argument("renderScene: image size must be 8..16384 px, got " +
                                std::to_string(config.width_px) + "x" +
                                std::to_string(config.height_px));
  }
  if (config.supersample < 1 || config.supersample > 4) {
    throw std::invalid_argument("renderScene: supersample must be 1..4, got " +
                                std::to_string(config.supersample));
  }
  if (config.sphere_segments < 6 || config.sphere_segments > 256) {
    throw std::invalid_argument("renderScene: sphere_segments must be 6..256");
  }
  if (!config.light_dir_C.allFinite() || config.light_dir_C.norm() < 1e-9) {
    throw std::invalid_argument("renderScene: light_dir_C must be a finite non-zero vector");
  }
  requireFinite(camera.W_eye, "camera eye");
  requireFinite(camera.W_target, "camera target");
  requireFinite(camera.W_up, "camera up");
  requirePositive(camera.near_m, "camera near_m");
}

// The unit shapes every primitive of one render is scaled from.
struct UnitShapes {
  UnitSurface sphere;
  UnitSurface tube;
  UnitSurface cylinder;
  UnitSurface box;
};

// Whether a primitive of opacity `a` is drawn in this pass (opaque or see-through); if so its
// alpha is set.
bool inPass(Rasteriser& r, double a, bool translucent) {
  if (!(a >= 0.0 && a <= 1.0))
    throw std::invalid_argument("renderScene: opacity must be in [0, 1]");
  if (a <= 0.0 || (a < 1.0) != translucent)
    return false;
  r.setAlpha(a);
  return true;
}

// One pass over the primitives in fixed order: meshes, spheres, capsules, boxes, cylinders.
void rasterisePass(Rasteriser& r, const RenderScene& scene, const UnitShapes& unit,
                   bool translucent) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (const auto& m : scene.meshes) {
    if (inPass(r, m.opacity, translucent))
      r.mesh(m);
  }
  for (const auto& s : scene.spheres) {
    requireFinite(s.W_centre, "sphere centre");
    requirePositive(s.radius_m, "sphere radius_m");
    if (inPass(r, s.opacity, translucent))
      r.surface(unit.sphere, I, s.W_centre, Vector3d::Constant(s.radius_m), s.colour);
  }
  for (const auto& c : scene.capsules) {
    requireFinite(c.W_a, "capsule end");
    requireFinite(c.W_b, "capsule end");
    requirePositive(c.radius_m, "capsule radius_m");
    if (!inPass(r, c.opacity, translucent))
      continue;
    const Vector3d axis = c.W_b - c.W_a;
    const double len = axis.norm();
    if (len > 1e-9) {
      r.surface(unit.tube, frameAlong(axis / len), 0.5 * (c.W_a + c.W_b),
                Vector3d(c.radius_m, c.radius_m, len), c.colour);
    }
    r.surface(unit.sphere, I, c.W_a, Vector3d::Constant(c.radius_m), c.colour);
    if (len > 1e-9)
      r.surface(unit.sphere, I, c.W_b, Vector3d::Constant(c.radius_m), c.colour);
  }
  for (const auto& b : scene.boxes) {
    requireFinitePose(b.W_T_B, "box");
    requirePositive(b.size_m.minCoeff(), "box size_m");
    if (inPass(r, b.opacity, translucent))
      r.surface(unit.box, b.W_T_B.linear(), b.W_T_B.translation(), b.size_m, b.colour);
  }
  for (const auto& c : scene.cylinders) {
    requireFinitePose(c.W_T_C, "cylinder");
    requirePositive(c.radius_m, "cylinder radius_m");
    requirePositive(c.length_m, "cylinder length_m");
    if (inPass(r, c.opacity, translucent)) {
      r.surface(unit.cylinder, c.W_T_C.linear(), c.W_T_C.translation(),
                Vector3d(c.radius_m, c.radius_m, c.length_m), c.colour);
    }
  }
}

}  // namespace

cv::Mat renderScene(const RenderScene& scene, const Camera& camera, const RenderConfig& config) {
  checkRenderInputs(camera, config);
  const int ss = config.supersample;
  Rasteriser r(camera, config, ss);
  const UnitShapes unit{unitSphere(config.sphere_segments),
                        unitCylinder(config.sphere_segments, false),
                        unitCylinder(config.sphere_segments, true), unitBox()};

  // Opaque primitives first, then the see-through ones over them, then lines on top of the
  // z-buffer.
  for (bool translucent : {false, true})
    rasterisePass(r, scene, unit, translucent);
  r.setAlpha(1.0);
  for (const auto& l : scene.polylines)
    r.polyline(l, ss);

  cv::Mat out;
  if (ss > 1) {
    cv::resize(r.image(), out, cv::Size(config.width_px, config.height_px), 0, 0, cv::INTER_AREA);
  } else {
    out = r.image();
  }
  drawOverlay(out, scene.overlay, config.overlay_font_scale);
  if (scene.overlay.scale_bar_m > 0.0) {
    drawScaleBar(out, scene.overlay.scale_bar_m, pixelsPerMetre(camera, config.height_px),
                 camera.projection != Projection::perspective ? ""
                 : scene.overlay.scale_bar_note.empty()       ? " at the target depth"
                                                              : scene.overlay.scale_bar_note,
                 config.overlay_font_scale);
  }
  return out;
}

double pixelsPerMetre(const Camera& camera, int height_px) {
  if (camera.projection == Projection::orthographic) {
    requirePositive(camera.ortho_height_m, "camera ortho_height_m");
    return height_px / camera.ortho_height_m;
  }
  requirePositive(camera.vertical_fov_rad, "camera vertical_fov_rad");
  const double d = (camera.W_eye - camera.W_target).norm();
  requirePositive(d, "camera eye-target distance");
  return 0.5 * height_px / (d * std::tan(0.5 * camera.vertical_fov_rad));
}

void drawScaleBar(cv::Mat& image, double length_m, double pixels_per_m, const std::string& suffix,
                  double font_scale) {
  if (!(std::isfinite(length_m) && length_m > 0.0 && std::isfinite(pixels_per_m) &&
        pixels_per_m > 0.0)) {
    throw std::invalid_argument("drawScaleBar: length and pixels per metre must be positive");
  }
  if (image.empty())
    return;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thick = font_scale >= 0.8 ? 2 : 1;
  const int len = static_cast<int>(std::lround(length_m * pixels_per_m));
  const std::string label = (length_m < 1.0 ? formatFixed(100.0 * length_m, 0) + " cm"
                                            : formatFixed(length_m, 1) + " m") +
                            suffix;
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(label, font, font_scale, thick, &baseline);
  const int w = std::max(len, ts.width) + 16, h = ts.height + baseline + 24;
  const cv::Rect panel = cv::Rect(image.cols - w - 8, image.rows - h - 8, w, h) &
                         cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat roi = image(panel);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(roi, 0.3, white, 0.7, 0.0, roi);
  const int x1 = image.cols - 16, x0 = x1 - len, y = image.rows - 18;
  const cv::Scalar ink(20, 20, 20);
  cv::line(image, {x0, y}, {x1, y}, ink, 3);
  cv::line(image, {x0, y - 6}, {x0, y + 4}, ink, 2);
  cv::line(image, {x1, y - 6}, {x1, y + 4}, ink, 2);
  cv::putText(image, label, {x1 - ts.width, y - 10}, font, font_scale, ink, thick, cv::LINE_AA);
}

// ---- Scene builders ---------------------------------------------------------------------------

void addArm(RenderScene& scene, const ArmPosture& posture, const ArmRadii& radii, Colour skin) {
  scene.capsules.push_back({posture.p_s, posture.p_e, radii.upper_arm, skin});
  scene.capsules.push_back({posture.p_e, posture.p_h, radii.forearm, skin});
  scene.spheres.push_back({posture.p_s, radii.shoulder, skin});
  scene.spheres.push_back({posture.p_e, radii.elbow, skin});
  const Eigen::Vector3d fore = posture.p_h - posture.p_e;
  const double n = fore.norm();
  const Eigen::Vector3d hand =
      n > 1e-12 ? Eigen::Vector3d(posture.p_h + radii.hand_offset * fore / n) : posture.p_h;
  scene.spheres.push_back({hand, radii.hand, skin});
}

void addCloth(RenderScene& scene, const std::vector<Eigen::Vector3d>& W_nodes,
              const std::vector<std::array<int, 3>>& triangles,
              const std::vector<std::uint8_t>& armscye_tagged, Colour cloth,
              Colour armscye_colour) {
  if (!armscye_tagged.empty() && armscye_tagged.size() != triangles.size()) {
    throw std::invalid_argument("addCloth: " + std::to_string(armscye_tagged.size()) +
                                " armscye tags for " + std::to_string(triangles.size()) +
                                " triangles");
  }
  SceneMesh m;
  m.W_vertices = W_nodes;
  m.triangles = triangles;
  m.colour = cloth;
  m.two_sided = true;
  if (!armscye_tagged.empty()) {
    m.triangle_colours.resize(triangles.size());
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      m.triangle_colours[i] = armscye_tagged[i] ? armscye_colour : cloth;
    }
  }
  scene.meshes.push_back(std::move(m));
}

void addRing(RenderScene& scene, const std::vector<Eigen::Vector3d>& W_nodes,
             const std::vector<int>& loop, Colour colour, int thickness_px) {
  ScenePolyline line;
  line.closed = true;
  line.colour = colour;
  line.thickness_px = thickness_px;
  line.depth_bias_m = 0.02;
  for (int i : loop) {
    if (i < 0 || static_cast<std::size_t>(i) >= W_nodes.size()) {
      throw std::invalid_argument("addRing: loop index " + std::to_string(i) + " out of range (" +
                                  std::to_string(W_nodes.size()) + " nodes)");
    }
    line.W_points.push_back(W_nodes[static_cast<std::size_t>(i)]);
  }
  scene.polylines.push_back(std::move(line));
}

void addPath(RenderScene& scene, const std::vector<Eigen::Vector3d>& W_points, Colour colour,
             int thickness_px, bool on_top) {
  ScenePolyline line;
  line.W_points = W_points;
  line.colour = colour;
  line.thickness_px = thickness_px;
  line.on_top = on_top;
  scene.polylines.push_back(std::move(line));
}

void addGripper(RenderScene& scene, const Eigen::Isometry3d& W_T_EE, double opening_m,
                Colour colour) {
  if (!(std::isfinite(opening_m) && opening_m >= 0.0)) {
    throw std::invalid_argument("addGripper: opening_m must be finite and >= 0");
  }
  const Eigen::Vector3d finger(0.02, 0.012, 0.05);  // [m]
  for (int side = -1; side <= 1; side += 2) {
    Eigen::Isometry3d EE_T_F = Eigen::Isometry3d::Identity();
    EE_T_F.translation() =
        Vector3d(0.0, side * (0.5 * opening_m + 0.5 * finger.y()), -0.5 * finger.z());
    scene.boxes.push_back({W_T_EE * EE_T_F, finger, colour});
  }
  Eigen::Isometry3d EE_T_P = Eigen::Isometry3d::Identity();
  EE_T_P.translation() = Vector3d(0.0, 0.0, -finger.z() - 0.02);
  scene.boxes.push_back(
      {W_T_EE * EE_T_P, Vector3d(0.05, opening_m + 2.0 * finger.y() + 0.04, 0.04), colour});
}

void addSoftHand(RenderScene& scene, const Eigen::Isometry3d& W_T_EE, Colour colour) {
  Eigen::Isometry3d EE_T_P = Eigen::Isometry3d::Identity();
  EE_T_P.translation() = Vector3d(0.0, 0.0, -0.05);
  scene.boxes.push_back({W_T_EE * EE_T_P, Vector3d(0.03, 0.085, 0.1), colour});
  // Four fingers from the palm's top edge along +z, slightly curled towards +x; the thumb at -y.
  for (int i = 0; i < 4; ++i) {
    const double y = -0.03 + 0.02 * i;
    const Vector3d a = W_T_EE * Vector3d(0.0, y, 0.0);
    const Vector3d b = W_T_EE * Vector3d(0.02, y, 0.075 - 0.008 * std::abs(i - 1.5));
    scene.capsules.push_back({a, b, 0.009, colour});
  }
  scene.capsules.push_back(
      {W_T_EE * Vector3d(0.0, -0.04, -0.045), W_T_EE * Vector3d(0.03, -0.07, 0.0), 0.01, colour});
}

// ---- Episode images ---------------------------------------------------------------------------

void writeImageAtomic(const std::string& path, const cv::Mat& image) {
  namespace fs = std::filesystem;
  if (image.empty())
    throw std::runtime_error("writeImageAtomic: empty image for " + path);
  const fs::path target(path);
  const std::string ext = target.extension().string();
  if (ext.empty())
    throw std::runtime_error("writeImageAtomic: no file extension in " + path);
  std::vector<uchar> buffer;
  std::string error;
  if (!codecs().encode(ext, image, buffer, error))
    throw std::runtime_error("writeImageAtomic: cannot encode " + path + " as " + ext + ": " +
                             error);
  // Images go only into folders that exist (a typo in --out should not grow a tree of them).
  std::error_code ec;
  if (target.has_parent_path() && !fs::is_directory(target.parent_path(), ec))
    throw std::runtime_error("writeImageAtomic: no folder " + target.parent_path().string());
  writeFileAtomic(path, std::string(buffer.begin(), buffer.end()));
}

cv::Mat makeFilmstrip(const std::vector<cv::Mat>& frames, const std::vector<std::string>& labels,
                      const FilmstripConfig& config) {
  if (frames.empty())
    throw std::invalid_argument("makeFilmstrip: no frames");
  if (!labels.empty() && labels.size() != frames.size()) {
    throw std::invalid_argument("makeFilmstrip: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(frames.size()) + " frames");
  }
  const cv::Size size = frames.front().size();
  for (const auto& f : frames) {
    if (f.empty() || f.size() != size || f.type() != CV_8UC3) {
      throw std::invalid_argument("makeFilmstrip: frames must be non-empty CV_8UC3 of one size");
    }
  }
  if (config.columns < 0 || config.tile_width_px < 0 || config.gap_px < 0 ||
      config.label_height_px < 0) {
    throw std::invalid_argument("makeFilmstrip: negative size in config");
  }
  const int n = static_cast<int>(frames.size());
  const int cols = config.columns == 0 ? n : std::min(config.columns, n);
  const int rows = (n + cols - 1) / cols;
  const int tw = config.tile_width_px == 0 ? size.width : config.tile_width_px;
  const int th = std::max(
      1, static_cast<int>(std::lround(static_cast<double>(size.height) * tw / size.width)));
  const int lh = labels.empty() ? 0 : config.label_height_px;
  const int g = config.gap_px;
  cv::Mat out(rows * (th + lh) + (rows + 1) * g, cols * tw + (cols + 1) * g, CV_8UC3,
              cv::Scalar(config.background.b, config.background.g, config.background.r));
  for (int i = 0; i < n; ++i) {
    const int x = g + (i % cols) * (tw + g);
    const int y = g + (i / cols) * (th + lh + g);
    cv::Mat tile;
    if (tw == size.width) {
      tile = frames[static_cast<std::size_t>(i)];
    } else {
      cv::resize(frames[static_cast<std::size_t>(i)], tile, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
    }
    tile.copyTo(out(cv::Rect(x, y, tw, th)));
    if (lh > 0) {
      const std::string& text = labels[static_cast<std::size_t>(i)];
      int baseline = 0;
      const cv::Size ts =
          cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, config.font_scale, 1, &baseline);
      const cv::Point org(x + std::max(0, (tw - ts.width) / 2), y + th + (lh + ts.height) / 2);
      cv::putText(out, text, org, cv::FONT_HERSHEY_SIMPLEX, config.font_scale,
                  cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
    }
  }
  return out;
}

struct VideoRecorder::Impl {
  void* writer = nullptr;  ///< the codec module's (image_codecs.hpp)
};

VideoRecorder::VideoRecorder(const std::string& path, double fps, cv::Size frame_size)
    : impl_(std::make_unique<Impl>()), path_(path), size_(frame_size) {
  namespace fs = std::filesystem;
  if (!(std::isfinite(fps) && fps > 0.0)) {
    throw std::invalid_argument("VideoRecorder: fps must be positive, got " + std::to_string(fps));
  }
  if (frame_size.width <= 0 || frame_size.height <= 0) {
    throw std::invalid_argument("VideoRecorder: empty frame size for " + path);
  }
  const fs::path target(path);
  // Same folder and extension, so the container is chosen by the final name's suffix.
  tmp_path_ = (target.parent_path() /
               ("." + target.stem().string() + ".part" + target.extension().string()))
                  .string();
  impl_->writer = codecs().open_mjpeg(tmp_path_, fps, frame_size);
  if (!impl_->writer) {
    throw std::runtime_error("VideoRecorder: cannot open an MJPG video writer for " + path +
                             " (this OpenCV build has no backend for the codec or container; "
                             "use an .avi file name or record snapshots instead)");
  }
}

VideoRecorder::~VideoRecorder() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; the temporary file is left for inspection.
  }
}

void VideoRecorder::write(const cv::Mat& frame) {
  if (closed_)
    throw std::logic_error("VideoRecorder: write after close for " + path_);
  if (frame.size() != size_ || frame.type() != CV_8UC3) {
    throw std::invalid_argument("VideoRecorder: frame must be CV_8UC3 " +
                                std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                                ", got " + std::to_string(frame.cols) + "x" +
                                std::to_string(frame.rows));
  }
  codecs().write_frame(impl_->writer, frame);
  ++frames_;
}

void VideoRecorder::close() {
  if (closed_)
    return;
  closed_ = true;
  codecs().close_writer(impl_->writer);
  impl_->writer = nullptr;
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec)
    throw std::runtime_error("VideoRecorder: cannot rename video to " + path_);
}

double psnr(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size() != b.size() || a.type() != b.type()) {
    throw std::invalid_argument("psnr: images must be non-empty with equal size and type");
  }
  const double sse = cv::norm(a, b, cv::NORM_L2SQR);
  if (sse == 0.0)
    return std::numeric_limits<double>::infinity();
  const double mse = sse / (static_cast<double>(a.total()) * a.channels());
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace armscye
