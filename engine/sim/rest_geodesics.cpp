#include "engine/sim/rest_geodesics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

namespace armscye {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Unfolds triangle strips from one vertex (at the origin of a flat chart) and records every
// vertex seen in a straight line through them.
struct Unfolder {
  const std::vector<Eigen::Vector3d>& rest;
  const std::vector<std::array<int, 3>>& triangles;
  const std::unordered_map<long long, std::array<int, 2>>& edge_tris;
  long long n = 0;
  int depth = 0;
  std::vector<std::pair<int, double>>* out = nullptr;

  double len(int a, int b) const {
    return (rest[static_cast<std::size_t>(a)] - rest[static_cast<std::size_t>(b)]).norm();
  }

  // Across edge (a, b) of triangle `from`, whose vertices sit at pa, pb in the chart; the
  // window [lo, hi] (counter-clockwise) is what the origin still sees through the edge.
  void cross(int from, int a, int b, const Eigen::Vector2d& pa, const Eigen::Vector2d& pb,
             const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int left) {
    if (left == 0) {
      return;
    }
    const auto it = edge_tris.find(std::min(a, b) * n + std::max(a, b));
    if (it == edge_tris.end()) {
      return;
    }
    const int t = it->second[0] == from ? it->second[1] : it->second[0];
    if (t < 0 || t == from) {
      return;
    }
    const auto& tri = triangles[static_cast<std::size_t>(t)];
    int c = -1;
    for (int v : tri) {
      if (v != a && v != b) {
        c = v;
      }
    }
    if (c < 0) {
      return;
    }
    // c's place in the chart: its distances to a and b, on the far side of the edge.
    const Eigen::Vector2d e = pb - pa;
    const double le = e.norm();
    if (!(le > 0.0)) {
      return;
    }
    const Eigen::Vector2d u = e / le;
    const double ca = len(c, a);
    const double cb = len(c, b);
    const double along = (ca * ca - cb * cb + le * le) / (2.0 * le);
    const double h = std::sqrt(std::max(0.0, ca * ca - along * along));
    Eigen::Vector2d nrm(-u.y(), u.x());
    if (cross2(e, -pa) > 0.0) {  // the origin lies on the normal's side: go the other way
      nrm = -nrm;
    }
    const Eigen::Vector2d pc = pa + along * u + h * nrm;
    if (cross2(lo, pc) >= 0.0 && cross2(pc, hi) >= 0.0) {
      out->emplace_back(c, pc.norm());
    }
    // The two far edges of the new triangle, each seen through its part of the window.
    const auto through = [&](int p, int q, const Eigen::Vector2d& pp, const Eigen::Vector2d& pq) {
      Eigen::Vector2d d1 = pp;
      Eigen::Vector2d d2 = pq;
      if (cross2(d1, d2) < 0.0) {
        std::swap(d1, d2);
      }
      const Eigen::Vector2d lo2 = cross2(lo, d1) > 0.0 ? d1 : lo;
      const Eigen::Vector2d hi2 = cross2(d2, hi) > 0.0 ? d2 : hi;
      if (cross2(lo2, hi2) > 0.0) {
        cross(t, p, q, pp, pq, lo2, hi2, left - 1);
      }
    };
    through(a, c, pa, pc);
    through(c, b, pc, pb);
  }

  // Every straight segment from vertex i that starts into triangle t.
  void fromTriangle(int i, int t) {
    const auto& tri = triangles[static_cast<std::size_t>(t)];
    int k = 0;
    while (k < 3 && tri[static_cast<std::size_t>(k)] != i) {
      ++k;
    }
    if (k == 3) {
      return;
    }
    const int a = tri[static_cast<std::size_t>((k + 1) % 3)];
    const int b = tri[static_cast<std::size_t>((k + 2) % 3)];
    const double la = len(i, a);
    const double lb = len(i, b);
    const double lab = len(a, b);
    if (!(la > 0.0) || !(lb > 0.0)) {
      return;
    }
    out->emplace_back(a, la);
    out->emplace_back(b, lb);
    const double cos_i = std::clamp((la * la + lb * lb - lab * lab) / (2.0 * la * lb), -1.0, 1.0);
    const Eigen::Vector2d pa(la, 0.0);
    const Eigen::Vector2d pb(lb * cos_i, lb * std::sqrt(1.0 - cos_i * cos_i));
    if (cross2(pa, pb) > 0.0) {
      cross(t, a, b, pa, pb, pa, pb, depth);
    }
  }
};

}  // namespace

RestDistanceGraph makeRestDistanceGraph(const std::vector<Eigen::Vector3d>& rest,
                                        const std::vector<std::array<int, 3>>& triangles,
                                        int unfold_depth) {
  const int n = static_cast<int>(rest.size());
  if (unfold_depth < 0) {
    throw std::invalid_argument("makeRestDistanceGraph: unfold depth must be >= 0");
  }
  std::unordered_map<long long, std::array<int, 2>> edge_tris;
  std::vector<std::vector<int>> vertex_tris(static_cast<std::size_t>(n));
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int v = tri[static_cast<std::size_t>(k)];
      if (v < 0 || v >= n) {
        throw std::invalid_argument("makeRestDistanceGraph: triangle " + std::to_string(t) +
                                    " has vertex " + std::to_string(v) + " outside [0, " +
                                    std::to_string(n) + ")");
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      throw std::invalid_argument("makeRestDistanceGraph: triangle " + std::to_string(t) +
                                  " repeats a vertex");
    }
    for (int k = 0; k < 3; ++k) {
      const int a = tri[static_cast<std::size_t>(k)];
      const int c = tri[static_cast<std::size_t>((k + 1) % 3)];
      auto [it, fresh] =
          edge_tris.try_emplace(static_cast<long long>(std::min(a, c)) * n + std::max(a, c),
                                std::array<int, 2>{static_cast<int>(t), -1});
      if (!fresh && it->second[1] < 0) {
        it->second[1] = static_cast<int>(t);  // a third triangle on one edge is not followed
      }
    }
  }
  RestDistanceGraph g;
  g.adjacency.resize(static_cast<std::size_t>(n));
  // Triangles per vertex, so each vertex unfolds only its own fan.
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int v : triangles[t]) {
      vertex_tris[static_cast<std::size_t>(v)].push_back(static_cast<int>(t));
    }
  }
  for (int i = 0; i < n; ++i) {
    auto& out = g.adjacency[static_cast<std::size_t>(i)];
    for (int t : vertex_tris[static_cast<std::size_t>(i)]) {
      Unfolder u{rest, triangles, edge_tris, n, unfold_depth, &out};
      u.fromTriangle(i, t);
    }
    // One entry per neighbour, its shortest straight segment.
    std::sort(out.begin(), out.end());
    std::vector<std::pair<int, double>> unique;
    for (const auto& e : out) {
      if (e.first == i) {
        continue;
      }
      if (unique.empty() || unique.back().first != e.first) {
        unique.push_back(e);
      }
    }
    out.swap(unique);
  }
  return g;
}

std::vector<double> restGeodesicDistances(const RestDistanceGraph& graph, int source) {
  const int n = static_cast<int>(graph.adjacency.size());
  if (source < 0 || source >= n) {
    throw std::invalid_argument("restGeodesicDistances: source " + std::to_string(source) +
                                " outside [0, " + std::to_string(n) + ")");
  }
  std::vector<double> d(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;  // ties broken by the vertex index: deterministic
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  d[static_cast<std::size_t>(source)] = 0.0;
  open.emplace(0.0, source);
  while (!open.empty()) {
    const auto [du, u] = open.top();
    open.pop();
    if (du > d[static_cast<std::size_t>(u)]) {
      continue;
    }
    for (const auto& [v, len] : graph.adjacency[static_cast<std::size_t>(u)]) {
      const double dv = du + len;
      if (dv < d[static_cast<std::size_t>(v)]) {
        d[static_cast<std::size_t>(v)] = dv;
        open.emplace(dv, v);
      }
    }
  }
  return d;
}

}  // namespace armscye
