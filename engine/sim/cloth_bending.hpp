// Bending of a fabric of measured bending rigidity B, as a force on the cloth's nodes.
//
// Why. Bullet's classic bending is extra distance links between nodes two edges apart, with a
// projection fraction in [0, 1] that is no material constant: on a finer grid each link spans
// less cloth, and from about 9 mm cells even a fraction of 1 no longer holds woven shirting
// (README, "Convergence in the discretisation"). A plate's bending energy has a grid-free form.
// For a fabric with no Poisson coupling between its two bending directions (a reasonable
// choice for wovens and knits; a Poisson ratio of 1, the Laplacian-squared form, makes saddles
// free: a clamped strip under it curled its edges and sagged 8x beam theory) it is
//   E = B / 2  integral |d^2 x / du^2|^2 dA   (the squared Frobenius norm of the Hessian of
//                                              the position over the flat fabric's u, v)
// which for a sheet that bends without stretching is B / 2 integral (kappa_1^2 + kappa_2^2) dA.
// Cloth's natural state is flat (woven and knitted fabric is; a sleeve is flat cloth sewn into
// a tube, so a sleeve does tend to flatten). Per vertex, the least-squares quadratic through
// its neighbours in the rest mesh's tangent coordinates (chord lengths, so a developable rest
// keeps its flat pattern's distances) gives the Hessian (a, b, c) as fixed combinations of
// the neighbours' positions; summed with each vertex's third of its triangles' area A_i,
//   E(X) = B / 2  tr(X^T Q X),   Q = sum_i A_i (h_a^T h_a + 2 h_b^T h_b + h_c^T h_c),
// a constant quadratic form built once on the rest mesh. E is invariant under rigid motions
// (the fit is exact for linear fields, and Q acts alike on x, y and z), and the force -B Q X is
// linear in the positions. Free edges need no special case: their fits are one-sided.
//
// Integration. Being linear, the force integrates by backward Euler, once per cloth step before
// Bullet's own position solve (one constant matrix for the three coordinates, solved by
// preconditioned conjugate gradients). Stable at any B, grid and step, which an explicit force is
// not: the stiffest mode of the shirting's fit on the 8.7 mm sleeve has omega dt = 1.9 at
// 1/400 s, at the explicit limit of 2, and it grows as 1 / grid^2. Backward Euler
// needs the step's other forces too: alone, (M + dt^2 B Q) dv = -dt B Q (x + dt v) holds a clamped
// strip only where dt^2 B Q is small against M (gravity's dv stops at the clamp, and B Q acting on
// that step shifts the balance). So the known other force, gravity, enters with its velocity change
// dv_o = g dt on free nodes:
//   (M + dt^2 B Q) dv_t = M dv_o - dt B Q (x + dt v),   dv_bend = dv_t - dv_o,
// whose rest state is exactly B Q x = M g. Links and contacts come after it as position
// corrections (feeding their last step's dv back in the same way was unstable at stiff B).
// Fixed nodes (zero inverse mass) get dv = 0. The force sums to zero over free nodes without
// fixed ones, so momentum is kept.
//
// Accuracy. Every vertex's fit is exact for quadratic fields, so a uniformly bent sheet stores
// the plate's energy on any grid; where the curvature changes within a few cells (a clamped
// root) the fit smears it and the cloth is softer: a clamped strip sags 1.7x beam theory on a
// 15 mm grid, 1.2x on 4.5 mm (test ClampedStripConvergesToBeamTheory). The fabric calibration
// therefore fits the rigidity on the garment's own grid to the measured bending length.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>

namespace armscye {

/// The bending form of one rest mesh: E = B / 2 tr(X^T Q X) for node positions X (n x 3).
struct BendingModel {
  int node_count = 0;
  Eigen::SparseMatrix<double> Q;  ///< n x n, symmetric positive semi-definite [1/m^2]
  int fitted_vertices = 0;        ///< vertices with a Hessian fit (too few neighbours: none)
};

/// Builds Q from the rest positions [m] and triangles. Throws std::invalid_argument on an index
/// outside the vertices or a degenerate (zero-area) triangle.
BendingModel makeBendingModel(const std::vector<Eigen::Vector3d>& rest,
                              const std::vector<std::array<int, 3>>& triangles);

/// Bending energy B / 2 tr(X^T Q X) [J] of positions X (n x 3) [m], B [N m].
double bendingEnergy(const BendingModel& model, double B, const Eigen::MatrixX3d& X);

/// Forces -B Q X [N] on each node.
Eigen::MatrixX3d bendingForces(const BendingModel& model, double B, const Eigen::MatrixX3d& X);

/// The implicit bending step of one cloth (its matrix M + dt^2 B Q and the last solution).
class BendingStep {
 public:
  /// `mass` [kg] per node, 0 for a fixed node. Throws std::invalid_argument on sizes that differ,
  /// B or dt not positive and finite, or a negative mass.
  BendingStep(const BendingModel& model, double B, const Eigen::VectorXd& mass, double dt);
  ~BendingStep();
  BendingStep(const BendingStep&) = delete;
  BendingStep& operator=(const BendingStep&) = delete;

  /// Bending's velocity change [m/s] of every node over one step from positions X, velocities V
  /// and the known other forces' velocity change dV_other (gravity's g dt on free nodes; zero
  /// without any); `dV` is resized. Solved iteratively from the previous call's solution.
  void velocityChange(const Eigen::MatrixX3d& X, const Eigen::MatrixX3d& V,
                      const Eigen::MatrixX3d& dV_other, Eigen::MatrixX3d& dV);

  /// Solves that fell back from conjugate gradients to the direct factorisation.
  int fallbacks() const;

 private:
  struct Solver;
  std::unique_ptr<Solver> solver_;
  Eigen::VectorXd mass_;  // 0 at fixed nodes
  double dt_;
  std::vector<bool> fixed_;
};

}  // namespace armscye
