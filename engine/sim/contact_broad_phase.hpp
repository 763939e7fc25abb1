// A conservative broad phase for the twin's cloth-on-body contact.
//
// Each step ClothWorld's exact contact test asks, for every body proxy, which free nodes lie
// within the proxy's reach (its radius plus the contact margin and the step's extra reach).
// Most nodes are far from most proxies, and nodes and proxies move little per step, so the
// broad phase keeps, per proxy, the nodes within the proxy's reach plus a skin, and rebuilds
// the lists only when the nodes' largest displacement since the build plus the proxy's own
// motion could have used up the skin. Between rebuilds a node outside a list cannot be within
// that proxy's reach (triangle inequality), so the exact test over a list finds exactly the
// contacts it finds over all nodes, in the same order (each list is in ascending node order).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <BulletSoftBody/btSoftBody.h>

namespace armscye {

/// A proxy as the broad phase sees it: every point closer than `reach` to the segment a-b may
/// be in contact (a capsule's axis and radius plus the margins; a sphere or any other shape's
/// bounding sphere: a = b).
struct BroadPhaseShape {
  btVector3 a{0, 0, 0};
  btVector3 b{0, 0, 0};
  double reach = 0.0;  ///< [m], >= 0
  bool active = true;  ///< an inactive shape has no candidates
};

/// Within a step (the proxies standing still) a node's clearance (its distance from a proxy
/// less the margin) falls at most as fast as the node moves, the distance being 1-Lipschitz:
/// true when the node, clear by `clear` [m] at x_clear, is at x still clear by more than
/// `slack` (the float rounding of the distances), so the exact test would find no contact.
inline bool stillClear(const btVector3& x, const btVector3& x_clear, btScalar clear,
                       btScalar slack) {
  const btScalar room = clear - slack;
  return room > 0 && (x - x_clear).length2() < room * room;
}

class ContactBroadPhase {
 public:
  /// skin_m: how far beyond each shape's reach the lists look [m], > 0 and finite (throws
  /// std::invalid_argument otherwise). Larger: longer lists, fewer rebuilds; the candidates'
  /// superset property does not depend on it.
  explicit ContactBroadPhase(double skin_m);

  /// Brings the lists up to date for the nodes' current positions (m_x) and the shapes (a
  /// rebuild when the skin may be used up, the node count or the shape count changed, or a
  /// shape became active). After it, candidates(k) holds every node i with
  /// |m_x(i) - segment k| <= shapes[k].reach (and possibly more), in ascending order.
  void update(const btSoftBody::tNodeArray& nodes, std::span<const BroadPhaseShape> shapes);

  /// Shape k's candidate nodes, ascending, after the last update.
  std::span<const int> candidates(std::size_t k) const { return lists_.at(k); }

  /// How many times the lists were rebuilt (for tests and profiling).
  long long rebuilds() const { return rebuilds_; }

 private:
  bool fresh(const btSoftBody::tNodeArray& nodes, std::span<const BroadPhaseShape> shapes) const;
  void rebuild(const btSoftBody::tNodeArray& nodes, std::span<const BroadPhaseShape> shapes);

  double skin_;
  std::vector<btVector3> x_built_;       // node positions at the last rebuild
  std::vector<BroadPhaseShape> built_;   // the shapes at the last rebuild
  std::vector<std::vector<int>> lists_;  // per shape: nodes within reach + skin at the build
  long long rebuilds_ = 0;
};

}  // namespace armscye
