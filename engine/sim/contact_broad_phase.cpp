#include "engine/sim/contact_broad_phase.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armscye {

namespace {

// Slack for the float rounding of the positions and of the exact test's own arithmetic: a few
// float ulps of coordinates up to about 100 m from the origin, far below any skin in use.
constexpr double kRoundingSlack = 1e-4;  // [m]

double length(const btVector3& v) {
  const double x = static_cast<double>(v.x());
  const double y = static_cast<double>(v.y());
  const double z = static_cast<double>(v.z());
  return std::sqrt(x * x + y * y + z * z);
}

// Distance of x from the segment a-b, in double.
double segmentDistance(const btVector3& x, const btVector3& a, const btVector3& b) {
  const double ab[3] = {static_cast<double>(b.x()) - a.x(), static_cast<double>(b.y()) - a.y(),
                        static_cast<double>(b.z()) - a.z()};
  const double ax[3] = {static_cast<double>(x.x()) - a.x(), static_cast<double>(x.y()) - a.y(),
                        static_cast<double>(x.z()) - a.z()};
  const double ab2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  const double dot = ax[0] * ab[0] + ax[1] * ab[1] + ax[2] * ab[2];
  const double t = ab2 > 0.0 ? std::clamp(dot / ab2, 0.0, 1.0) : 0.0;
  double r2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double r = ax[k] - t * ab[k];
    r2 += r * r;
  }
  return std::sqrt(r2);
}

}  // namespace

ContactBroadPhase::ContactBroadPhase(double skin_m) : skin_(skin_m) {
  if (!std::isfinite(skin_m) || skin_m <= 0.0) {
    throw std::invalid_argument("ContactBroadPhase: skin must be finite and > 0 m, got " +
                                std::to_string(skin_m));
  }
}

// The lists still hold every node within reach when no node has moved, and no shape has moved
// or grown, by more than the skin in all since the build: a node outside shape k's list was
// farther than reach_b + skin from the built segment; it is now at least that less its own
// displacement D and the segment's (every point of a segment moves at most as far as the
// farther of its ends) from the current one, which is beyond the current reach while
// D + motion + growth stays within the skin. Not fresh on any non-finite value.
bool ContactBroadPhase::fresh(const btSoftBody::tNodeArray& nodes,
                              std::span<const BroadPhaseShape> shapes) const {
  if (rebuilds_ == 0 || x_built_.size() != static_cast<std::size_t>(nodes.size()) ||
      built_.size() != shapes.size()) {
    return false;
  }
  btScalar d2_max = 0;
  for (int i = 0; i < nodes.size(); ++i) {
    const btScalar d2 = (nodes[i].m_x - x_built_[static_cast<std::size_t>(i)]).length2();
    if (!(d2 <= d2_max)) {  // NaN too: the check below then fails
      d2_max = d2;
    }
  }
  const double D = std::sqrt(static_cast<double>(d2_max));
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const BroadPhaseShape& s = shapes[k];
    const BroadPhaseShape& s0 = built_[k];
    if (!s.active) {
      continue;
    }
    const double motion = std::max(length(s.a - s0.a), length(s.b - s0.b));
    const double growth = std::max(0.0, s.reach - s0.reach);
    if (!s0.active || !(D + motion + growth + kRoundingSlack <= skin_)) {
      return false;
    }
  }
  return true;
}

void ContactBroadPhase::rebuild(const btSoftBody::tNodeArray& nodes,
                                std::span<const BroadPhaseShape> shapes) {
  const std::size_t n = static_cast<std::size_t>(nodes.size());
  x_built_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    x_built_[i] = nodes[static_cast<int>(i)].m_x;
  }
  built_.assign(shapes.begin(), shapes.end());
  lists_.resize(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    std::vector<int>& list = lists_[k];
    list.clear();
    const BroadPhaseShape& s = shapes[k];
    if (!s.active) {
      continue;
    }
    const double limit = s.reach + skin_;
    for (std::size_t i = 0; i < n; ++i) {
      // `!(d > limit)`: a non-finite position stays a candidate, as the exhaustive test keeps it
      if (!(segmentDistance(x_built_[i], s.a, s.b) > limit)) {
        list.push_back(static_cast<int>(i));
      }
    }
  }
  ++rebuilds_;
}

void ContactBroadPhase::update(const btSoftBody::tNodeArray& nodes,
                               std::span<const BroadPhaseShape> shapes) {
  if (!fresh(nodes, shapes)) {
    rebuild(nodes, shapes);
  }
}

}  // namespace armscye
