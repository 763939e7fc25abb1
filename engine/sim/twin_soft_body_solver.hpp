// Bullet's soft-body solver with only the per-step work the twin reads.
//
// ClothWorld's tick callback runs the whole position loop (links, tethers, contacts, grasp) and
// sets the velocities itself (Bullet's piterations is 0), so of btDefaultSoftBodySolver's three
// per-step passes over each soft body:
//   solveConstraints  has nothing left to do: no position, velocity or drift iterations, no
//                     anchors, no clusters; it only prepared the velocity solve's link
//                     constants, which nothing reads.
//   integrateMotion   only recomputes the face and node normals, which nothing reads (no
//                     aerodynamic, pressure or volume forces; the contacts use the proxies' own
//                     geometry or Bullet's SDF, never the cloth's normals).
//   predictMotion     keeps the runtime constants, gravity and the node forces, and the
//                     integration, the same operations in the same order as Bullet's; it drops
//                     the forces pass (aerodynamics per node and per face, pressure, volume: all
//                     zero when kLF = kDG = kPR = kVC = 0), the cluster and pose passes (none),
//                     and, unless Bullet's own collision detection makes contacts
//                     (bullet_collision), the bounds and the node tree it queries.
// A body configured with anything these passes act on (forces, iterations, clusters, anchors,
// joints, a pose, self-collision) gets Bullet's full passes. Results are the same bit for bit
// (a test holds the solver to btDefaultSoftBodySolver's node states).
#pragma once

#include <BulletSoftBody/btDefaultSoftBodySolver.h>
#include <BulletSoftBody/btSoftBody.h>

namespace armscye {

class TwinSoftBodySolver : public btDefaultSoftBodySolver {
 public:
  /// bullet_collision: Bullet's collision detection makes contacts (it needs the bounds and the
  /// node tree), as with ClothWorld's ArmContact::sparse_sdf.
  explicit TwinSoftBodySolver(bool bullet_collision = false)
      : bullet_collision_(bullet_collision) {}

  /// See the constructor; ClothWorld sets it from its ArmContact.
  void setBulletCollision(bool on) { bullet_collision_ = on; }

  void predictMotion(btScalar dt) override;
  void solveConstraints(btScalar dt) override;
  void updateSoftBodies() override;

  /// True when none of the dropped passes would act on `sb` (its forces, iterations, clusters,
  /// anchors, joints, pose and self-collision are all off).
  static bool twinOnly(const btSoftBody& sb);

 private:
  bool bullet_collision_ = false;
};

}  // namespace armscye
