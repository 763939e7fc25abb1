#include "engine/sim/garment_mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <Eigen/Geometry>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include "engine/io/errors.hpp"

namespace armscye {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

constexpr double kMaxCoordinate = 1e6;  // largest accepted vertex coordinate [m]

// Grid-hashed weld: a vertex joins the first earlier representative within `tol`.
std::vector<int> weldVertices(const std::vector<Eigen::Vector3d>& in, double tol,
                              std::vector<Eigen::Vector3d>& out) {
  struct KeyHash {
    std::size_t operator()(const std::array<long long, 3>& k) const {
      // Unsigned: wraps instead of overflowing for cells far from the origin.
      const auto u = [](long long v) { return static_cast<std::uint64_t>(v); };
      return static_cast<std::size_t>(u(k[0]) * 73856093ULL ^ u(k[1]) * 19349663ULL ^
                                      u(k[2]) * 83492791ULL);
    }
  };
  const double cell = std::max(tol, 1e-12);
  std::unordered_map<std::array<long long, 3>, std::vector<int>, KeyHash> grid;
  std::vector<int> remap(in.size());
  out.clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d& p = in[i];
    const std::array<long long, 3> key = {std::llround(std::floor(p.x() / cell)),
                                          std::llround(std::floor(p.y() / cell)),
                                          std::llround(std::floor(p.z() / cell))};
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx) {
      for (int dy = -1; dy <= 1 && found < 0; ++dy) {
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it == grid.end()) {
            continue;
          }
          for (int w : it->second) {
            if ((out[static_cast<std::size_t>(w)] - p).norm() <= tol) {
              found = w;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = static_cast<int>(out.size());
      out.push_back(p);
      grid[key].push_back(found);
    }
    remap[i] = found;
  }
  return remap;
}

double pointLoopDistance(const GarmentMesh& mesh, const std::vector<int>& loop,
                         const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int v : loop) {
    best = std::min(best, (mesh.vertices[static_cast<std::size_t>(v)] - p).norm());
  }
  return best;
}

// The border between the tagged body and the untagged sleeve: the edges whose two triangles
// carry different tags, walked into one ordered loop from its smallest vertex. No such edge, or
// a border with ends (the tag covers only a stretch of the edge): no body, the held edge is the
// seam. Two closed borders, or one that branches, are an error.
std::vector<int> seamLoop(const GarmentMesh& mesh, const std::string& source) {
  std::vector<std::array<int, 3>> uses;  // (min, max, tag) per triangle edge
  uses.reserve(mesh.triangles.size() * 3);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    for (int e = 0; e < 3; ++e) {
      const int a = t[static_cast<std::size_t>(e)];
      const int b = t[static_cast<std::size_t>((e + 1) % 3)];
      uses.push_back({std::min(a, b), std::max(a, b), mesh.armscye_tagged[i] != 0 ? 1 : 0});
    }
  }
  std::sort(uses.begin(), uses.end());
  std::vector<std::vector<int>> nb(mesh.vertices.size());
  std::size_t n_edges = 0;
  for (std::size_t i = 0; i + 1 < uses.size(); ++i) {
    if (uses[i][0] == uses[i + 1][0] && uses[i][1] == uses[i + 1][1] &&
        uses[i][2] != uses[i + 1][2]) {
      nb[static_cast<std::size_t>(uses[i][0])].push_back(uses[i][1]);
      nb[static_cast<std::size_t>(uses[i][1])].push_back(uses[i][0]);
      ++n_edges;
    }
  }
  if (n_edges == 0) {
    return mesh.heldEdge();
  }
  // A border that ends (a tag on part of the edge only, marking where to hold) is no body.
  for (const auto& n : nb) {
    if (n.size() == 1) {
      return mesh.heldEdge();
    }
  }
  int start = -1;
  for (std::size_t v = 0; v < nb.size(); ++v) {
    if (nb[v].empty()) {
      continue;
    }
    if (nb[v].size() != 2) {
      throw SetupError(source +
                       ": the armscye body's border with the sleeve (the seam) "
                       "must be one closed loop, but vertex " +
                       std::to_string(v) + " has " + std::to_string(nb[v].size()) + " seam edges");
    }
    if (start < 0) {
      start = static_cast<int>(v);
    }
  }
  std::vector<int> loop;
  int prev = -1;
  int cur = start;
  do {
    loop.push_back(cur);
    const auto& n = nb[static_cast<std::size_t>(cur)];
    const int next = n[0] != prev ? n[0] : n[1];
    prev = cur;
    cur = next;
  } while (cur != start && loop.size() <= n_edges);
  if (loop.size() != n_edges) {
    throw SetupError(source +
                     ": the armscye body's border with the sleeve (the seam) "
                     "must be one closed loop, found " +
                     std::to_string(n_edges) + " seam edges in more than one loop");
  }
  return loop;
}

}  // namespace

const std::vector<int>& GarmentMesh::heldEdge() const {
  if (held_loop < 0 || held_loop >= static_cast<int>(boundary_loops.size())) {
    throw std::logic_error("GarmentMesh '" + name + "': held edge not set");
  }
  return boundary_loops[static_cast<std::size_t>(held_loop)];
}

const std::vector<int>& GarmentMesh::seamRing() const {
  if (seam.empty()) {
    throw std::logic_error("GarmentMesh '" + name + "': armscye seam not set");
  }
  return seam;
}

std::string garmentPresetName(GarmentPreset preset) {
  switch (preset) {
    case GarmentPreset::short_rigid_sleeve:
      return "short_rigid_sleeve";
    case GarmentPreset::long_rigid_sleeve:
      return "long_rigid_sleeve";
    case GarmentPreset::long_soft_sleeve:
      return "long_soft_sleeve";
  }
  throw std::invalid_argument("presetName: unknown GarmentPreset value");
}

GarmentPreset garmentPresetFromName(const std::string& name) {
  for (GarmentPreset p : {GarmentPreset::short_rigid_sleeve, GarmentPreset::long_rigid_sleeve,
                          GarmentPreset::long_soft_sleeve}) {
    if (garmentPresetName(p) == name) {
      return p;
    }
  }
  throw std::invalid_argument("unknown garment preset '" + name +
                              "', expected short_rigid_sleeve, long_rigid_sleeve or "
                              "long_soft_sleeve");
}

// The presets are one shirt: U.S. commercial standard for men's dress shirts (1950s, as summarised
// by sizes.com, "men's shirts"), neck size 15 in. That standard gives a 14 in neck 19.5 in around
// the armhole and 14.75 in around the sleeve (at the biceps line, just below the armhole), both
// +0.5 in per 0.5 in of neck, so size 15: armhole 20.5 in = 0.5207 m (r 0.0829 m), sleeve
// 15.75 in = 0.4001 m (r 0.0637 m). Why 15: the common adult size, and over the mannequin's
// upper-arm proxy (r 0.05 m, Table III) it leaves 1.4 cm of radial ease at the biceps line.
// The rest is reasoned, not from the standard:
//  - long sleeve: US sleeve lengths run from the centre back of the neck to the wrist; 32 in,
//    the shortest usual length of a 15 neck (the mannequin's shoulder-to-wrist is only
//    0.517 m), minus half the yoke (assumed 18 in across the back, shoulder point to shoulder
//    point) is 23 in = 0.584 m of sleeve, 6.7 cm past the wrist on a straight arm, what a bent
//    elbow takes up;
//  - cap: 0.13 m, within the 12-15 cm of a dress shirt's low cap; the seam is modelled as a
//    plane ring, so the cap is where the tube narrows from the armhole to the biceps;
//  - cuff: left unbuttoned with its placket open, so the opening is the sleeve's lower edge
//    before its pleats, assumed 12 in (0.305 m, r 0.0485 m): a 10 in cuff band plus two 1 in
//    pleats. A buttoned cuff (about 0.23 m around) would not pass the hand sphere (r 0.035 m
//    and the 4 mm cloth margin);
//  - short sleeve: the same shirt's short sleeve, same armhole, cap and biceps, 0.25 m from
//    the shoulder seam to the hem (about 10 in), its opening the biceps width (the hem is not
//    narrowed: the sleeve is straight below the cap).
SleeveParams sleeveParams(GarmentPreset preset) {
  SleeveParams p;  // the long sleeve of the size-15 shirt
  switch (preset) {
    case GarmentPreset::short_rigid_sleeve:
      p.length = 0.25;
      p.r_cuff = p.r_biceps;
      p.target_nodes = 1150;  // about the long sleeve's spacing
      break;
    case GarmentPreset::long_rigid_sleeve:
      break;
    case GarmentPreset::long_soft_sleeve:
      break;  // the same shirt cut in jersey: only the material differs
  }
  return p;
}

double sleeveRadius(const SleeveParams& p, double x) {
  x = std::clamp(x, 0.0, p.length);
  if (x <= p.cap_height)
    return p.r_armscye + (p.r_biceps - p.r_armscye) * x / p.cap_height;
  return p.r_biceps + (p.r_cuff - p.r_biceps) * (x - p.cap_height) / (p.length - p.cap_height);
}

double sleeveArea(const SleeveParams& p) {
  const double pi = std::numbers::pi;
  // Lateral area of a frustum: pi (r1 + r2) times its slant height.
  const auto frustum = [&](double r1, double r2, double h) {
    return pi * (r1 + r2) * std::hypot(h, r2 - r1);
  };
  const double r_out = p.r_armscye + p.body_width;
  return frustum(p.r_armscye, p.r_biceps, p.cap_height) +
         frustum(p.r_biceps, p.r_cuff, p.length - p.cap_height) +
         pi * (r_out * r_out - p.r_armscye * p.r_armscye);
}

namespace {

void checkSleeveParams(const SleeveParams& params, const std::string& name) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(params.length) || !positive(params.r_armscye) || !positive(params.r_biceps) ||
      !positive(params.r_cuff) || !positive(params.cap_height) || !positive(params.body_width)) {
    throw std::invalid_argument("makeSleeve '" + name +
                                "': length, radii, cap height and body width must be finite "
                                "and > 0");
  }
  if (!(params.cap_height < params.length)) {
    throw std::invalid_argument(
        "makeSleeve '" + name + "': cap_height (" + std::to_string(params.cap_height) +
        " m) must be shorter than the sleeve length (" + std::to_string(params.length) + " m)");
  }
  if (params.target_nodes < 50) {
    throw std::invalid_argument("makeSleeve '" + name + "': target_nodes must be >= 50");
  }
}

// The sleeve's ring and segment counts.
struct SleeveGrid {
  int n_around = 0;
  int n_cap = 0;    // segments from the seam to the biceps line
  int n_below = 0;  // segments from the biceps line to the cuff
  int n_body = 0;
  int along() const { return n_cap + n_below; }
};

SleeveGrid sleeveGrid(const SleeveParams& params) {
  const double pi = std::numbers::pi;
  const double area = sleeveArea(params);
  const double cap = params.cap_height;
  const double below = params.length - cap;  // biceps line to cuff
  // The ring count around follows the area-weighted mean radius of the tube, so the edges
  // around are as long as those along it on average (long sleeve: 1.38x at the seam, 0.81x at
  // the cuff).
  const double tube_area = area - pi * (std::pow(params.r_armscye + params.body_width, 2) -
                                        params.r_armscye * params.r_armscye);
  const double r_mean = tube_area / (2.0 * pi * params.length);

  // Pick a square-ish spacing h whose ring/segment counts give about target_nodes nodes.
  double h = std::sqrt(area / params.target_nodes);
  SleeveGrid g;
  for (int iter = 0; iter < 8; ++iter) {
    g.n_around = std::max(8, static_cast<int>(std::lround(2.0 * pi * r_mean / h)));
    g.n_cap = std::max(1, static_cast<int>(std::lround(cap / h)));
    g.n_below = std::max(1, static_cast<int>(std::lround(below / h)));
    g.n_body = std::max(1, static_cast<int>(std::lround(params.body_width / h)));
    const double nodes = static_cast<double>(g.n_around) * (g.n_cap + g.n_below + 1 + g.n_body);
    h *= std::sqrt(nodes / params.target_nodes);
  }
  return g;
}

// Tube rings j = 0 (seam) .. n_cap (biceps line) .. n_along (cuff), then body rings
// m = 1 .. n_body at x = 0. The body's rings share the tube's n_around, so its triangles
// stretch radially by up to r_out / r_armscye in the tangential direction; that keeps the seam
// a plain ring of the tube.
std::vector<Eigen::Vector3d> sleeveVertices(const SleeveParams& params, const SleeveGrid& g) {
  const double pi = std::numbers::pi;
  const double cap = params.cap_height;
  const double below = params.length - cap;
  const int n_around = g.n_around;
  std::vector<Eigen::Vector3d> verts;
  const auto ring_point = [&](double x, double r, int k) {
    const double th = 2.0 * pi * k / n_around;
    return Eigen::Vector3d(x, r * std::cos(th), r * std::sin(th));
  };
  for (int j = 0; j <= g.along(); ++j) {
    // Each part spaced evenly, so a ring lies exactly on the biceps line.
    const double x = j <= g.n_cap ? cap * j / g.n_cap : cap + below * (j - g.n_cap) / g.n_below;
    const double r = sleeveRadius(params, x);
    for (int k = 0; k < n_around; ++k) {
      verts.push_back(ring_point(x, r, k));
    }
  }
  for (int m = 1; m <= g.n_body; ++m) {
    const double r = params.r_armscye + params.body_width * m / g.n_body;
    for (int k = 0; k < n_around; ++k) {
      verts.push_back(ring_point(0.0, r, k));
    }
  }
  return verts;
}

// Quads split along alternating diagonals (keeps the mesh free of a helical bias); tag 0 on
// the tube, 1 on the body.
void sleeveTriangles(const SleeveGrid& g, std::vector<std::array<int, 3>>& tris,
                     std::vector<std::uint8_t>& tags) {
  const int n_around = g.n_around;
  const int n_along = g.along();
  const auto tube_idx = [&](int j, int k) { return j * n_around + (k % n_around); };
  const auto body_idx = [&](int m, int k) {
    return m == 0 ? tube_idx(0, k) : (n_along + m) * n_around + (k % n_around);
  };
  const auto add_quad = [&](int a, int b, int c, int d, bool alt, bool flip, std::uint8_t tag) {
    std::array<int, 3> t1 = alt ? std::array<int, 3>{a, b, c} : std::array<int, 3>{a, b, d};
    std::array<int, 3> t2 = alt ? std::array<int, 3>{a, c, d} : std::array<int, 3>{b, c, d};
    if (flip) {
      std::swap(t1[1], t1[2]);
      std::swap(t2[1], t2[2]);
    }
    tris.push_back(t1);
    tris.push_back(t2);
    tags.push_back(tag);
    tags.push_back(tag);
  };
  for (int j = 0; j < n_along; ++j) {
    for (int k = 0; k < n_around; ++k) {
      add_quad(tube_idx(j, k), tube_idx(j, k + 1), tube_idx(j + 1, k + 1), tube_idx(j + 1, k),
               (j + k) % 2 == 0, false, 0);
    }
  }
  for (int m = 0; m < g.n_body; ++m) {
    for (int k = 0; k < n_around; ++k) {
      // Flipped so the shared seam edges are traversed in opposite directions.
      add_quad(body_idx(m, k), body_idx(m, k + 1), body_idx(m + 1, k + 1), body_idx(m + 1, k),
               (m + k) % 2 == 0, true, 1);
    }
  }
}

}  // namespace

GarmentMesh makeSleeve(const SleeveParams& params, const std::string& name) {
  checkSleeveParams(params, name);
  const SleeveGrid grid = sleeveGrid(params);
  const std::vector<Eigen::Vector3d> verts = sleeveVertices(params, grid);
  std::vector<std::array<int, 3>> tris;
  std::vector<std::uint8_t> tags;
  sleeveTriangles(grid, tris, tags);
  GarmentMesh mesh = buildGarmentMesh(verts, tris, tags, MeshLoadOptions{}, name);
  mesh.name = name;
  return mesh;
}

std::vector<std::pair<int, int>> edgeUses(const std::vector<std::array<int, 3>>& triangles) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(triangles.size() * 3);
  for (const auto& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[static_cast<std::size_t>(e)];
      const int b = t[static_cast<std::size_t>((e + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

std::vector<std::pair<int, int>> uniqueEdges(const std::vector<std::array<int, 3>>& triangles) {
  std::vector<std::pair<int, int>> edges = edgeUses(triangles);
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

std::vector<std::vector<int>> boundaryLoops(int vertex_count,
                                            const std::vector<std::array<int, 3>>& triangles,
                                            const std::string& source) {
  // Count edge uses with a sorted edge list (deterministic, no hashing).
  const std::vector<std::pair<int, int>> edges = edgeUses(triangles);
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(vertex_count));
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) {
      ++j;
    }
    const std::size_t uses = j - i;
    if (uses > 2) {
      throw SetupError(source + ": non-manifold mesh, edge between welded vertices " +
                       std::to_string(edges[i].first) + " and " + std::to_string(edges[i].second) +
                       " is used by " + std::to_string(uses) +
                       " triangles (at most 2 allowed; indices count from 0 after welding)");
    }
    if (uses == 1) {
      neighbours[static_cast<std::size_t>(edges[i].first)].push_back(edges[i].second);
      neighbours[static_cast<std::size_t>(edges[i].second)].push_back(edges[i].first);
    }
    i = j;
  }
  for (int v = 0; v < vertex_count; ++v) {
    const std::size_t n = neighbours[static_cast<std::size_t>(v)].size();
    if (n != 0 && n != 2) {
      throw SetupError(source + ": non-manifold mesh, boundary vertex " + std::to_string(v) +
                       " has " + std::to_string(n) + " open edges (expected 2)");
    }
  }
  // Walk each loop from its smallest vertex index.
  std::vector<std::vector<int>> loops;
  std::vector<bool> visited(static_cast<std::size_t>(vertex_count), false);
  for (int start = 0; start < vertex_count; ++start) {
    if (visited[static_cast<std::size_t>(start)] ||
        neighbours[static_cast<std::size_t>(start)].empty()) {
      continue;
    }
    std::vector<int> loop;
    int prev = -1;
    int cur = start;
    while (!visited[static_cast<std::size_t>(cur)]) {
      visited[static_cast<std::size_t>(cur)] = true;
      loop.push_back(cur);
      const auto& nb = neighbours[static_cast<std::size_t>(cur)];
      const int next = (nb[0] != prev) ? nb[0] : nb[1];
      prev = cur;
      cur = next;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

namespace {

void checkMeshInput(const std::vector<Eigen::Vector3d>& vertices,
                    const std::vector<std::array<int, 3>>& triangles,
                    const std::vector<std::uint8_t>& armscye_tagged, const std::string& source) {
  if (!armscye_tagged.empty() && armscye_tagged.size() != triangles.size()) {
    throw std::invalid_argument(source + ": one armscye tag per triangle expected");
  }
  for (const auto& p : vertices) {
    if (!p.allFinite()) {
      throw SetupError(source + ": non-finite vertex position");
    }
    // Keeps the weld grid's cell indices far inside long long (1e6 m is no garment).
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
      throw SetupError(source + ": vertex coordinate beyond 1e6 m (expected metres)");
    }
  }
  for (const auto& t : triangles) {
    for (int v : t) {
      if (v < 0 || v >= static_cast<int>(vertices.size())) {
        throw SetupError(source + ": triangle index " + std::to_string(v) + " out of range");
      }
    }
  }
}

// The triangles on welded vertices, without degenerate ones, with their tags; throws on a
// duplicate triangle or none left.
void cleanTriangles(const std::vector<std::array<int, 3>>& triangles,
                    const std::vector<std::uint8_t>& armscye_tagged, const std::vector<int>& remap,
                    const std::string& source, std::vector<std::array<int, 3>>& tris,
                    std::vector<std::uint8_t>& tags) {
  std::vector<std::array<int, 3>> seen;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    std::array<int, 3> t;
    for (int e = 0; e < 3; ++e) {
      t[static_cast<std::size_t>(e)] =
          remap[static_cast<std::size_t>(triangles[i][static_cast<std::size_t>(e)])];
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      continue;
    }
    std::array<int, 3> key = t;
    std::sort(key.begin(), key.end());
    seen.push_back(key);
    tris.push_back(t);
    tags.push_back(armscye_tagged.empty() ? 0 : armscye_tagged[i]);
  }
  {
    // Duplicate triangles would read as non-manifold edges; reject them explicitly.
    std::vector<std::array<int, 3>> sorted = seen;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      throw SetupError(source + ": duplicate triangle (same three vertices twice)");
    }
  }
  if (tris.empty()) {
    throw SetupError(source + ": no triangles");
  }
}

// The held loop: the armscye by tag (the loop with most vertices on tagged triangles), else
// the loop nearest the configured grasp point.
int heldLoop(const GarmentMesh& mesh, const MeshLoadOptions& options, const std::string& source) {
  std::vector<std::uint8_t> vertex_tagged(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (mesh.armscye_tagged[i] != 0) {
      for (int v : mesh.triangles[i]) {
        vertex_tagged[static_cast<std::size_t>(v)] = 1;
      }
    }
  }
  int best = -1;
  std::size_t best_count = 0;
  for (std::size_t l = 0; l < mesh.boundary_loops.size(); ++l) {
    std::size_t count = 0;
    for (int v : mesh.boundary_loops[l]) {
      count += vertex_tagged[static_cast<std::size_t>(v)];
    }
    if (count > best_count) {
      best_count = count;
      best = static_cast<int>(l);
    }
  }
  if (best < 0 && options.grasp_point) {
    // Fallback: the loop nearest the configured grasp point.
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t l = 0; l < mesh.boundary_loops.size(); ++l) {
      const double d = pointLoopDistance(mesh, mesh.boundary_loops[l], *options.grasp_point);
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(l);
      }
    }
  }
  if (best < 0) {
    throw SetupError(source + ": no triangle carries the armscye tag '" + options.armscye_tag +
                     "' and no grasp point is configured to choose among " +
                     std::to_string(mesh.boundary_loops.size()) + " boundary loops");
  }
  return best;
}

}  // namespace

GarmentMesh buildGarmentMesh(const std::vector<Eigen::Vector3d>& vertices,
                             const std::vector<std::array<int, 3>>& triangles,
                             const std::vector<std::uint8_t>& armscye_tagged,
                             const MeshLoadOptions& options, const std::string& source) {
  checkMeshInput(vertices, triangles, armscye_tagged, source);
  // Weld, then drop degenerate and duplicate triangles.
  std::vector<Eigen::Vector3d> welded;
  const std::vector<int> remap = weldVertices(vertices, options.weld_tolerance, welded);
  std::vector<std::array<int, 3>> tris;
  std::vector<std::uint8_t> tags;
  cleanTriangles(triangles, armscye_tagged, remap, source, tris, tags);
  // Compact away vertices no triangle uses.
  std::vector<int> used(welded.size(), -1);
  GarmentMesh mesh;
  mesh.name = source;
  for (auto& t : tris) {
    for (int& v : t) {
      if (used[static_cast<std::size_t>(v)] < 0) {
        used[static_cast<std::size_t>(v)] = static_cast<int>(mesh.vertices.size());
        mesh.vertices.push_back(welded[static_cast<std::size_t>(v)]);
      }
      v = used[static_cast<std::size_t>(v)];
    }
  }
  mesh.triangles = std::move(tris);
  mesh.armscye_tagged = std::move(tags);
  mesh.boundary_loops =
      boundaryLoops(static_cast<int>(mesh.vertices.size()), mesh.triangles, source);
  if (mesh.boundary_loops.size() < 2) {
    throw SetupError(source +
                     ": a sleeve needs at least 2 boundary loops (armscye and cuff), found " +
                     std::to_string(mesh.boundary_loops.size()) +
                     (mesh.boundary_loops.empty() ? " (closed surface)" : ""));
  }
  mesh.held_loop = heldLoop(mesh, options, source);
  mesh.seam = seamLoop(mesh, source);
  return mesh;
}

namespace {

// One property of a PLY element: a scalar, or a list (a count, then that many items).
struct PlyProperty {
  bool list = false;
  std::string count_type;  // list only
  std::string type;        // the scalar's, or the list items' type
};

struct PlyElement {
  std::string name;
  std::uintmax_t rows = 0;
  std::vector<PlyProperty> properties;
};

constexpr std::uintmax_t kMaxPlyListCount = 64;  // no garment polygon or per-row list is longer

// Size in bytes of a PLY scalar type; 0 for a name that is not one.
std::size_t plyTypeSize(const std::string& t) {
  static const std::unordered_map<std::string, std::size_t> sizes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(t);
  return it == sizes.end() ? 0 : it->second;
}

// The value of a binary scalar of PLY type `t` at `p` (plyTypeSize(t) bytes); a double holds
// every 8/16/32-bit integer exactly, so signed, unsigned and float counts compare alike.
double plyBinaryValue(const unsigned char* p, const std::string& t, bool big_endian) {
  const std::size_t n = plyTypeSize(t);
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bits |= std::uint64_t{p[big_endian ? i : n - 1 - i]} << (8 * (n - 1 - i));
  }
  if (t == "float" || t == "float32") {
    float f = 0.0F;
    const auto b32 = static_cast<std::uint32_t>(bits);
    std::memcpy(&f, &b32, sizeof f);
    return f;
  }
  if (t == "double" || t == "float64") {
    double d = 0.0;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  const bool is_signed = t == "char" || t == "short" || t == "int" || t[0] == 'i';
  if (is_signed && (bits >> (8 * n - 1)) != 0) {
    return static_cast<double>(static_cast<std::int64_t>(bits) - (std::int64_t{1} << (8 * n)));
  }
  return static_cast<double>(bits);
}

std::string plyCountText(double c) {
  if (std::isfinite(c) && c == std::floor(c) && std::abs(c) < 1e18) {
    return std::to_string(static_cast<long long>(c));
  }
  std::ostringstream os;
  os << c;
  return os.str();
}

// Binary body: assimp reads each list by its count (4000000000 faces' worth of indices from a
// 200-byte file), so walk the rows the header declares, check every list count and that the
// body holds what the header promises. Rows are numbered from 0, as PLY indices are.
void checkPlyBinaryBody(const std::string& path, std::istream& in,
                        const std::vector<PlyElement>& elements, bool big_endian) {
  const std::vector<char> body((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
  const auto* data = reinterpret_cast<const unsigned char*>(body.data());
  std::uintmax_t at = 0;  // bytes of the body walked so far
  const auto short_body = [&](const PlyElement& e, std::uintmax_t row) {
    return SetupError(path + ": PLY element '" + e.name + "' row " + std::to_string(row) +
                      ": body ends after " + std::to_string(body.size()) +
                      " bytes, the header promises more (" + std::to_string(e.rows) +
                      " rows of element '" + e.name + "')");
  };
  for (const PlyElement& e : elements) {
    const bool has_list = std::any_of(e.properties.begin(), e.properties.end(),
                                      [](const PlyProperty& p) { return p.list; });
    if (!has_list) {
      // Fixed-size rows: skip the element at once (rows <= file size, sizes <= 8: no overflow).
      std::uintmax_t row_size = 0;
      for (const PlyProperty& p : e.properties) {
        row_size += plyTypeSize(p.type);
      }
      if (row_size != 0 && (body.size() - at) / row_size < e.rows) {
        throw short_body(e, (body.size() - at) / row_size);
      }
      at += row_size * e.rows;
      continue;
    }
    for (std::uintmax_t r = 0; r < e.rows; ++r) {
      for (const PlyProperty& p : e.properties) {
        const std::size_t size = plyTypeSize(p.list ? p.count_type : p.type);
        if (body.size() - at < size) {
          throw short_body(e, r);
        }
        if (!p.list) {
          at += size;
          continue;
        }
        const double c = plyBinaryValue(data + at, p.count_type, big_endian);
        at += size;
        if (!std::isfinite(c) || c < 0.0 || c != std::floor(c)) {
          throw SetupError(path + ": PLY element '" + e.name + "' row " + std::to_string(r) +
                           ": list count " + plyCountText(c) +
                           " is not a count (expected a whole number 0.." +
                           std::to_string(kMaxPlyListCount) + ")");
        }
        if (c > static_cast<double>(kMaxPlyListCount)) {
          throw SetupError(path + ": PLY element '" + e.name + "' row " + std::to_string(r) +
                           ": list count " + plyCountText(c) + " exceeds " +
                           std::to_string(kMaxPlyListCount));
        }
        const std::uintmax_t items = static_cast<std::uintmax_t>(c) * plyTypeSize(p.type);
        if (body.size() - at < items) {
          throw short_body(e, r);
        }
        at += items;
      }
    }
  }
}

bool isPlyCount(const std::string& c) {
  return !c.empty() &&
         std::all_of(c.begin(), c.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; });
}

// ASCII body: assimp allocates each list by its count token, so a count no file could hold
// ("5555555555") exhausts memory; counts must be integers the file can back.
void checkPlyAsciiBody(const std::string& path, std::istream& in,
                       const std::vector<PlyElement>& elements, std::uintmax_t file_size) {
  std::string token;
  for (const PlyElement& e : elements) {
    for (std::uintmax_t r = 0; r < e.rows; ++r) {
      for (const PlyProperty& p : e.properties) {
        if (!(in >> token)) {
          return;  // short body: assimp reports it
        }
        if (!p.list) {
          continue;
        }
        if (!isPlyCount(token) || token.size() > 15 || std::stoull(token) > file_size) {
          throw SetupError(path + ": PLY list count '" + token.substr(0, 32) +
                           "' is not a count the file can hold");
        }
        if (std::stoull(token) > kMaxPlyListCount) {  // the binary body's limit
          throw SetupError(path + ": PLY element '" + e.name + "' row " + std::to_string(r) +
                           ": list count " + token + " exceeds " +
                           std::to_string(kMaxPlyListCount));
        }
        for (std::uintmax_t i = std::stoull(token); i > 0 && in >> token; --i) {
        }
      }
    }
  }
}

// What the header's lines so far declare.
struct PlyHeader {
  bool ascii = false;
  bool binary = false;
  bool big_endian = false;
  std::vector<PlyElement> elements;
};

// Whether header line `line_no` with words `w` (not end_header) is well formed; records the
// format, element or property it declares.
bool plyHeaderLine(const std::string& path, int line_no, const std::vector<std::string>& w,
                   std::uintmax_t file_size, PlyHeader& h) {
  static const std::set<std::string> ply_types = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  if (line_no == 1) {
    return w.size() == 1 && w[0] == "ply";
  }
  if (w.empty() || w[0] == "comment" || w[0] == "obj_info") {
    return true;
  }
  if (w[0] == "format") {
    const bool ok = w.size() == 3;
    h.ascii = ok && w[1] == "ascii";
    h.binary = ok && (w[1] == "binary_little_endian" || w[1] == "binary_big_endian");
    h.big_endian = ok && w[1] == "binary_big_endian";
    return ok;
  }
  if (w[0] == "element") {
    const bool ok = w.size() == 3 && isPlyCount(w[2]);
    // assimp allocates the declared count up front (1.2 GB for 1e8 vertices of a 100-byte
    // file); every entry takes at least one byte of the file.
    if (ok && (w[2].size() > 15 || std::stoull(w[2]) > file_size)) {
      throw SetupError(path + ":" + std::to_string(line_no) + ": PLY element '" + w[1] +
                       "' declares " + w[2] + " entries, more than the file's " +
                       std::to_string(file_size) + " bytes hold");
    }
    if (ok) {
      h.elements.push_back({w[1], std::stoull(w[2]), {}});
    }
    return ok;
  }
  if (w[0] == "property") {
    bool ok = (w.size() == 3 && ply_types.count(w[1]) != 0) ||
              (w.size() == 5 && w[1] == "list" && ply_types.count(w[2]) != 0 &&
               ply_types.count(w[3]) != 0);
    ok = ok && !h.elements.empty();
    if (ok) {
      h.elements.back().properties.push_back(w.size() == 5 ? PlyProperty{true, w[2], w[3]}
                                                           : PlyProperty{false, "", w[1]});
    }
    return ok;
  }
  return false;
}

// assimp 5.2's PLY importer loops forever on some malformed headers (a property without a name,
// test/fuzz/regressions/garment_mesh/assimp-ply-hang-*): check the header's grammar first.
void checkPlyHeader(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  std::string line;
  PlyHeader header;
  for (int line_no = 1; std::getline(in, line) && line_no <= 1000; ++line_no) {
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string word; ls >> word;) {
      w.push_back(word);
    }
    if (line_no != 1 && !w.empty() && w[0] == "end_header") {
      if (header.ascii) {
        checkPlyAsciiBody(path, in, header.elements, file_size);
      } else if (header.binary) {
        checkPlyBinaryBody(path, in, header.elements, header.big_endian);
      }
      return;
    }
    if (!plyHeaderLine(path, line_no, w, file_size, header)) {
      throw SetupError(path + ":" + std::to_string(line_no) + ": malformed PLY header line '" +
                       line +
                       "' (expected ply, format, comment, element NAME COUNT, "
                       "property TYPE NAME, property list TYPE TYPE NAME or end_header)");
    }
  }
  throw SetupError(path + ": PLY header without end_header");
}

// Whether an imported mesh lies in the armscye region: its name or its material's contains
// `tag` (lower case; empty: none does).
bool isTagged(const aiScene* scene, const aiMesh* m, const std::string& tag) {
  if (tag.empty()) {
    return false;
  }
  if (lower(m->mName.C_Str()).find(tag) != std::string::npos) {
    return true;
  }
  if (m->mMaterialIndex < scene->mNumMaterials) {
    aiString mat_name;
    if (scene->mMaterials[m->mMaterialIndex]->Get(AI_MATKEY_NAME, mat_name) == AI_SUCCESS &&
        lower(mat_name.C_Str()).find(tag) != std::string::npos) {
      return true;
    }
  }
  return false;
}

// Triangles gathered from an imported scene, with their vertices and armscye tags.
struct TriangleSoup {
  std::vector<Eigen::Vector3d> verts;
  std::vector<std::array<int, 3>> tris;
  std::vector<std::uint8_t> tags;
};

void addMesh(const aiScene* scene, const aiMesh* m, const aiMatrix4x4& T, const std::string& tag,
             TriangleSoup& soup) {
  const int base = static_cast<int>(soup.verts.size());
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const aiVector3D p = T * m->mVertices[i];
    soup.verts.emplace_back(p.x, p.y, p.z);
  }
  const std::uint8_t t = isTagged(scene, m, tag) ? 1 : 0;
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    const aiFace& face = m->mFaces[f];
    // Points and lines carry no cloth; a polygon is fanned from its first corner.
    for (unsigned c = 2; c < face.mNumIndices; ++c) {
      soup.tris.push_back({base + static_cast<int>(face.mIndices[0]),
                           base + static_cast<int>(face.mIndices[c - 1]),
                           base + static_cast<int>(face.mIndices[c])});
      soup.tags.push_back(t);
    }
  }
}

// Every mesh instance of `node` and its children, with the nodes' accumulated transform.
void addNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
             const std::string& tag, TriangleSoup& soup) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    if (node->mMeshes[i] < scene->mNumMeshes) {
      addMesh(scene, scene->mMeshes[node->mMeshes[i]], T, tag, soup);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    addNode(scene, node->mChildren[c], T, tag, soup);
  }
}

}  // namespace

// A file that is not there is bad input (InputError); one that is there but does not load or
// fails the mesh checks is a garment no scene can be built from (SetupError).
GarmentMesh loadGarmentMesh(const std::string& path, const MeshLoadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path + ": garment mesh file not found");
  }
  if (lower(std::filesystem::path(path).extension().string()) == ".ply") {
    checkPlyHeader(path);
  }
  Assimp::Importer importer;
  // No assimp post-processing: Debian's assimp aborts the whole process (ai_assert in
  // Triangulate) on some malformed files instead of failing the import. Polygons are fanned
  // below and vertices welded by buildGarmentMesh; the validation only rejects bad data.
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (scene == nullptr) {
    throw SetupError(path + ": assimp could not read the mesh: " + importer.GetErrorString());
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mNumMeshes == 0) {
    throw SetupError(path + ": assimp found no complete mesh in the file");
  }
  const std::string tag = lower(options.armscye_tag);

  // Gather every triangle of every node instance, with the node's accumulated transform.
  TriangleSoup soup;
  if (scene->mRootNode != nullptr) {
    addNode(scene, scene->mRootNode, aiMatrix4x4(), tag, soup);
  } else {
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
      addMesh(scene, scene->mMeshes[i], aiMatrix4x4(), tag, soup);
    }
  }
  if (soup.tris.empty()) {
    throw SetupError(path + ": the file has no triangles");
  }
  GarmentMesh mesh = buildGarmentMesh(soup.verts, soup.tris, soup.tags, options, path);
  mesh.name = std::filesystem::path(path).stem().string();
  return mesh;
}

namespace {

// The assimp exporter for the path's extension; prefer glTF 2 over glTF 1 where both match.
// Both failures are the caller's path, so bad input (InputError), not a failed run.
std::string exportFormat(Assimp::Exporter& exporter, const std::string& path) {
  std::string ext = lower(std::filesystem::path(path).extension().string());
  if (!ext.empty() && ext[0] == '.') {
    ext.erase(0, 1);
  }
  std::string format;
  for (std::size_t i = 0; i < exporter.GetExportFormatCount(); ++i) {
    const aiExportFormatDesc* d = exporter.GetExportFormatDescription(i);
    if (lower(d->fileExtension) != ext) {
      continue;
    }
    const std::string id = d->id;
    if (format.empty() || (id.back() == '2' && format.back() != '2')) {
      format = id;
    }
  }
  if (format.empty()) {
    throw InputError(path + ": assimp has no exporter for the extension '" + ext + "'");
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw InputError(path + ": the folder " + parent.string() + " does not exist");
  }
  return format;
}

// Per-vertex normals (area weighted, not normalised) for viewers; the loader ignores them.
std::vector<Eigen::Vector3d> vertexNormals(const GarmentMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d n = (mesh.vertices[static_cast<std::size_t>(t[1])] - a)
                                  .cross(mesh.vertices[static_cast<std::size_t>(t[2])] - a);
    for (int v : t) {
      normals[static_cast<std::size_t>(v)] += n;
    }
  }
  return normals;
}

// The groups the mesh has triangles of: 0 = sleeve, 1 = armscye region.
std::vector<int> meshGroups(const GarmentMesh& mesh) {
  std::vector<int> groups;
  for (int g = 0; g < 2; ++g) {
    for (std::uint8_t t : mesh.armscye_tagged) {
      if (t == g) {
        groups.push_back(g);
        break;
      }
    }
  }
  if (mesh.armscye_tagged.size() != mesh.triangles.size()) {
    groups = {0};
  }
  return groups;
}

// Group g's triangles as an aiMesh of their own vertices (in first-use order).
aiMesh* groupMesh(const GarmentMesh& mesh, const std::vector<Eigen::Vector3d>& normals, int g) {
  std::vector<int> local(mesh.vertices.size(), -1);
  std::vector<int> order;
  std::vector<std::array<int, 3>> faces;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const int tag = mesh.armscye_tagged.size() == mesh.triangles.size()
                        ? static_cast<int>(mesh.armscye_tagged[i])
                        : 0;
    if (tag != g) {
      continue;
    }
    std::array<int, 3> f;
    for (int e = 0; e < 3; ++e) {
      const int v = mesh.triangles[i][static_cast<std::size_t>(e)];
      if (local[static_cast<std::size_t>(v)] < 0) {
        local[static_cast<std::size_t>(v)] = static_cast<int>(order.size());
        order.push_back(v);
      }
      f[static_cast<std::size_t>(e)] = local[static_cast<std::size_t>(v)];
    }
    faces.push_back(f);
  }
  auto* m = new aiMesh();
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(order.size());
  m->mVertices = new aiVector3D[order.size()];
  m->mNormals = new aiVector3D[order.size()];
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Eigen::Vector3d& p = mesh.vertices[static_cast<std::size_t>(order[i])];
    Eigen::Vector3d n = normals[static_cast<std::size_t>(order[i])];
    n = n.norm() > 0.0 ? n.normalized() : Eigen::Vector3d::UnitZ();
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()),
                                 static_cast<ai_real>(p.z()));
    m->mNormals[i] = aiVector3D(static_cast<ai_real>(n.x()), static_cast<ai_real>(n.y()),
                                static_cast<ai_real>(n.z()));
  }
  m->mNumFaces = static_cast<unsigned>(faces.size());
  m->mFaces = new aiFace[faces.size()];
  for (std::size_t i = 0; i < faces.size(); ++i) {
    m->mFaces[i].mNumIndices = 3;
    m->mFaces[i].mIndices = new unsigned[3];
    for (int e = 0; e < 3; ++e) {
      m->mFaces[i].mIndices[e] = static_cast<unsigned>(faces[i][static_cast<std::size_t>(e)]);
    }
  }
  return m;
}

}  // namespace

void exportGarmentMesh(const GarmentMesh& mesh, const std::string& path) {
  Assimp::Exporter exporter;
  const std::string format = exportFormat(exporter, path);
  const std::vector<Eigen::Vector3d> normals = vertexNormals(mesh);

  // One aiMesh per group: 0 = sleeve, 1 = armscye region.
  aiScene scene;
  const std::vector<int> groups = meshGroups(mesh);
  scene.mNumMeshes = static_cast<unsigned>(groups.size());
  scene.mMeshes = new aiMesh*[groups.size()];
  scene.mNumMaterials = static_cast<unsigned>(groups.size());
  scene.mMaterials = new aiMaterial*[groups.size()];
  scene.mRootNode = new aiNode();
  scene.mRootNode->mName = aiString(mesh.name.empty() ? std::string("garment") : mesh.name);
  scene.mRootNode->mNumMeshes = static_cast<unsigned>(groups.size());
  scene.mRootNode->mMeshes = new unsigned[groups.size()];
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const int g = groups[gi];
    const char* label = g == 1 ? "armscye" : "sleeve";
    aiMesh* m = groupMesh(mesh, normals, g);
    scene.mMeshes[gi] = m;
    m->mName = aiString(label);
    m->mMaterialIndex = static_cast<unsigned>(gi);
    auto* mat = new aiMaterial();
    const aiString mat_name(label);
    mat->AddProperty(&mat_name, AI_MATKEY_NAME);
    scene.mMaterials[gi] = mat;
    scene.mRootNode->mMeshes[gi] = static_cast<unsigned>(gi);
  }
  if (exporter.Export(&scene, format, path) != AI_SUCCESS) {
    throw std::runtime_error(path + ": assimp export (" + format +
                             ") failed: " + exporter.GetErrorString());
  }
}

Eigen::Vector3d loopCentroid(const GarmentMesh& mesh, const std::vector<int>& loop) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : loop) {
    c += mesh.vertices[static_cast<std::size_t>(v)];
  }
  return loop.empty() ? c : Eigen::Vector3d(c / static_cast<double>(loop.size()));
}

double loopMeanRadius(const GarmentMesh& mesh, const std::vector<int>& loop) {
  const Eigen::Vector3d c = loopCentroid(mesh, loop);
  double r = 0.0;
  for (int v : loop) {
    r += (mesh.vertices[static_cast<std::size_t>(v)] - c).norm();
  }
  return loop.empty() ? 0.0 : r / static_cast<double>(loop.size());
}

}  // namespace armscye
