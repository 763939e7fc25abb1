#include "engine/sim/cloth_bending.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>

namespace armscye {

namespace {

// Vertex i's neighbours within `rings` edges (sorted, i excluded).
std::vector<int> ringsAround(const std::vector<std::vector<int>>& adj, int i, int rings) {
  std::vector<int> out = {i};
  std::size_t begin = 0;
  for (int r = 0; r < rings; ++r) {
    const std::size_t end = out.size();
    for (std::size_t k = begin; k < end; ++k) {
      for (int j : adj[static_cast<std::size_t>(out[k])]) {
        if (std::find(out.begin(), out.end(), j) == out.end()) {
          out.push_back(j);
        }
      }
    }
    begin = end;
  }
  out.erase(out.begin());
  std::sort(out.begin(), out.end());
  return out;
}

// Per vertex: its neighbours, its area-weighted normal and a third of its triangles' area.
struct RestGeometry {
  std::vector<std::vector<int>> adj;
  std::vector<Eigen::Vector3d> normal;
  Eigen::VectorXd area;
};

RestGeometry restGeometry(const std::vector<Eigen::Vector3d>& rest,
                          const std::vector<std::array<int, 3>>& triangles) {
  const int n = static_cast<int>(rest.size());
  const auto at = [&](int i) -> const Eigen::Vector3d& {
    return rest[static_cast<std::size_t>(i)];
  };
  RestGeometry g;
  g.adj.resize(static_cast<std::size_t>(n));
  g.normal.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  g.area = Eigen::VectorXd::Zero(n);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[static_cast<std::size_t>(k)] < 0 || t[static_cast<std::size_t>(k)] >= n) {
        throw std::invalid_argument("bending model: triangle index " +
                                    std::to_string(t[static_cast<std::size_t>(k)]) +
                                    " outside the " + std::to_string(n) + " vertices");
      }
    }
    const Eigen::Vector3d a2 = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
    if (!(a2.norm() > 0.0)) {
      throw std::invalid_argument("bending model: a triangle of zero area (vertices " +
                                  std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " +
                                  std::to_string(t[2]) + ")");
    }
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(t[static_cast<std::size_t>(k)]);
      g.normal[i] += a2;
      g.area[static_cast<Eigen::Index>(i)] += a2.norm() / 6.0;
      for (int m = 1; m < 3; ++m) {
        const int j = t[static_cast<std::size_t>((k + m) % 3)];
        if (std::find(g.adj[i].begin(), g.adj[i].end(), j) == g.adj[i].end()) {
          g.adj[i].push_back(j);
        }
      }
    }
  }
  return g;
}

// The `count` vertices of `ring` nearest vertex i (ties kept), sorted by index.
std::vector<int> nearestOf(const std::vector<Eigen::Vector3d>& rest, int i,
                           const std::vector<int>& ring, std::size_t count) {
  const auto at = [&](int v) -> const Eigen::Vector3d& {
    return rest[static_cast<std::size_t>(v)];
  };
  std::vector<std::pair<double, int>> by_distance;
  for (int j : ring) {
    by_distance.emplace_back((at(j) - at(i)).norm(), j);
  }
  std::sort(by_distance.begin(), by_distance.end());
  std::size_t keep = std::min(count, by_distance.size());
  while (keep < by_distance.size() &&
         by_distance[keep].first < by_distance[keep - 1].first * (1.0 + 1e-6)) {
    ++keep;  // ties kept: the choice does not depend on the vertex order
  }
  std::vector<int> out;
  for (std::size_t k = 0; k < keep; ++k) {
    out.push_back(by_distance[k].second);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The quadratic fit of vertex i (normal `nrm`, area `area_i`) through the neighbourhood `nb`:
// false when it is not well conditioned, else its A_i (a^2 + 2 b^2 + c^2) added to `q`.
bool fitVertex(const std::vector<Eigen::Vector3d>& rest, int i, const Eigen::Vector3d& nrm,
               const std::vector<int>& nb, double area_i, std::vector<Eigen::Triplet<double>>& q) {
  constexpr double kMaxCondition = 30.0;
  const auto at = [&](int v) -> const Eigen::Vector3d& {
    return rest[static_cast<std::size_t>(v)];
  };
  const auto m = static_cast<Eigen::Index>(nb.size());
  Eigen::Vector3d e1 = at(nb[0]) - at(i);
  e1 = (e1 - e1.dot(nrm) * nrm).normalized();
  const Eigen::Vector3d e2 = nrm.cross(e1);
  Eigen::MatrixXd A(m, 5);
  double reach = 0.0;
  for (Eigen::Index k = 0; k < m; ++k) {
    // Tangent-plane direction, rest chord length (a developable rest keeps its flat
    // distances).
    const Eigen::Vector3d d = at(nb[static_cast<std::size_t>(k)]) - at(i);
    const Eigen::Vector3d p = d - d.dot(nrm) * nrm;
    const double s = p.norm() > 0.0 ? d.norm() / p.norm() : 0.0;
    const double u = s * p.dot(e1);
    const double v = s * p.dot(e2);
    A.row(k) << u, v, 0.5 * u * u, u * v, 0.5 * v * v;
    reach += d.norm() / static_cast<double>(m);
  }
  Eigen::MatrixXd scaled = A;
  scaled.leftCols(2) /= reach;
  scaled.rightCols(3) /= reach * reach;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv[4] > 0.0) || sv[0] / sv[4] > kMaxCondition) {
    return false;
  }
  // Rows 2..4 of the pseudo-inverse map the differences to (a, b, c).
  const Eigen::MatrixXd P = A.completeOrthogonalDecomposition().pseudoInverse();
  const double weights[3] = {1.0, 2.0, 1.0};
  std::vector<std::pair<int, double>> row;
  for (int h = 0; h < 3; ++h) {
    row.clear();
    double ci = 0.0;
    for (Eigen::Index k = 0; k < m; ++k) {
      row.emplace_back(nb[static_cast<std::size_t>(k)], P(2 + h, k));
      ci -= P(2 + h, k);
    }
    row.emplace_back(i, ci);
    const double w = weights[h] * area_i;
    for (const auto& [r, lr] : row) {
      for (const auto& [c, lc] : row) {
        q.emplace_back(r, c, w * lr * lc);
      }
    }
  }
  return true;
}

}  // namespace

BendingModel makeBendingModel(const std::vector<Eigen::Vector3d>& rest,
                              const std::vector<std::array<int, 3>>& triangles) {
  const int n = static_cast<int>(rest.size());

  // Adjacency, area-weighted vertex normals and each vertex's third of its triangles' area.
  const RestGeometry g = restGeometry(rest, triangles);
  const Eigen::VectorXd& area = g.area;

  // Per vertex, the least-squares quadratic through its neighbours in rest tangent coordinates
  // (u, v): x_j - x_i = g_u u + g_v v + a u^2 / 2 + b u v + c v^2 / 2, so (a, b, c) are fixed
  // combinations of the x_j - x_i and Q sums A_i (a^2 + 2 b^2 + c^2). The neighbourhood is the
  // smallest that fits well: the 1-ring, the 2-ring's nearest 8 (a valence-4 vertex of the
  // sleeves' grid, an edge), the 2-ring, the 3-ring. "Well": the fit's design matrix, in units
  // of the neighbourhood's mean distance, has a condition number of at most kMaxCondition (a
  // near-degenerate fit turns millimetres into huge curvatures: one stiff node in a soft cloth).
  BendingModel model;
  model.node_count = n;
  std::vector<Eigen::Triplet<double>> q;
  for (int i = 0; i < n; ++i) {
    if (!(area[i] > 0.0)) {
      continue;
    }
    const Eigen::Vector3d nrm = g.normal[static_cast<std::size_t>(i)].normalized();
    // Built one at a time, as far as needed: the 1-ring fits most vertices.
    std::vector<int> ring2;
    for (int candidate = 0; candidate < 4; ++candidate) {
      if (candidate == 1) {
        ring2 = ringsAround(g.adj, i, 2);
      }
      const std::vector<int> nb = candidate == 0   ? ringsAround(g.adj, i, 1)
                                  : candidate == 1 ? nearestOf(rest, i, ring2, 8)
                                  : candidate == 2 ? ring2
                                                   : ringsAround(g.adj, i, 3);
      if (nb.size() < 6) {
        continue;
      }
      if (!fitVertex(rest, i, nrm, nb, area[i], q)) {
        continue;
      }
      ++model.fitted_vertices;
      break;
    }
  }
  model.Q.resize(n, n);
  model.Q.setFromTriplets(q.begin(), q.end());
  return model;
}

double bendingEnergy(const BendingModel& model, double B, const Eigen::MatrixX3d& X) {
  return 0.5 * B * (X.transpose() * (model.Q * X)).trace();
}

Eigen::MatrixX3d bendingForces(const BendingModel& model, double B, const Eigen::MatrixX3d& X) {
  return -B * (model.Q * X);
}

// Conjugate gradients on M + dt^2 B Q, Jacobi-preconditioned and warm-started from the last
// step's solution: the matrix is close to its diagonal on the garments' grids (its condition
// number is 1 + (omega dt)^2 for the stiffest bending mode, about 1.4 for the scene's sleeve,
// 4.6 at 4000 nodes), so a few sparse products replace a sparse LDL^T solve that cost as much
// as the rest of the cloth step (0.37 ms of 1250 nodes). The three
// coordinates are solved together (row-major, one pass over the matrix). A solve that has not
// converged in kMaxIterations falls back to a sparse LDL^T factorisation, made once when first
// needed (a very stiff fabric on a very fine grid).
struct BendingStep::Solver {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  static constexpr int kMaxIterations = 60;
  // Residual / right-hand side (Frobenius). The right-hand side carries gravity's M g dt, so
  // this leaves errors of ~1e-8 m/s per step; about 5 iterations on the scene's sleeve.
  static constexpr double kTolerance = 1e-6;
  Eigen::SparseMatrix<double> A;  // M + dt^2 B Q, the free block (column-major)
  Eigen::SparseMatrix<double, Eigen::RowMajor> A_rows, BQ_rows;
  Eigen::VectorXd inv_diagonal;
  Rows y, b, r, z, p, q, xv;
  std::unique_ptr<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>> ldlt;
  int fallbacks = 0;

  void solve() {
    r.noalias() = b - A_rows * y;
    z = inv_diagonal.asDiagonal() * r;
    p = z;
    Eigen::RowVector3d rz = (r.cwiseProduct(z)).colwise().sum();
    const double stop = kTolerance * b.norm() + 1e-300;
    for (int k = 0; k < kMaxIterations; ++k) {
      if (r.norm() <= stop) {
        return;
      }
      q.noalias() = A_rows * p;
      const Eigen::RowVector3d pq = (p.cwiseProduct(q)).colwise().sum();
      Eigen::RowVector3d alpha;
      for (int c = 0; c < 3; ++c) {
        alpha[c] = pq[c] > 0.0 ? rz[c] / pq[c] : 0.0;
      }
      y += p * alpha.asDiagonal();
      r -= q * alpha.asDiagonal();
      z = inv_diagonal.asDiagonal() * r;
      const Eigen::RowVector3d rz_next = (r.cwiseProduct(z)).colwise().sum();
      Eigen::RowVector3d beta;
      for (int c = 0; c < 3; ++c) {
        beta[c] = rz[c] > 0.0 ? rz_next[c] / rz[c] : 0.0;
      }
      p = z + p * beta.asDiagonal();
      rz = rz_next;
    }
    if (r.norm() <= stop) {
      return;
    }
    if (!ldlt) {
      ldlt = std::make_unique<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>(A);
    }
    ++fallbacks;
    const Eigen::MatrixX3d exact = ldlt->solve(Eigen::MatrixX3d(b));
    y = exact;
  }
};

BendingStep::BendingStep(const BendingModel& model, double B, const Eigen::VectorXd& mass,
                         double dt)
    : solver_(std::make_unique<Solver>()), dt_(dt) {
  const int n = model.node_count;
  if (mass.size() != n || model.Q.rows() != n) {
    throw std::invalid_argument("bending step: " + std::to_string(mass.size()) +
                                " masses for a model of " + std::to_string(n) + " nodes");
  }
  if (!(B > 0.0) || !std::isfinite(B) || !(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("bending step: B and dt must be positive and finite");
  }
  fixed_.assign(static_cast<std::size_t>(n), false);
  mass_ = mass;
  for (int i = 0; i < n; ++i) {
    if (!(mass[i] >= 0.0)) {
      throw std::invalid_argument("bending step: negative mass at node " + std::to_string(i));
    }
    fixed_[static_cast<std::size_t>(i)] = mass[i] == 0.0;
  }

  // The right-hand side's B Q keeps every column (a fixed node still bends its neighbours) but
  // no fixed row (its dv is 0); the system M + dt^2 B Q is the free nodes' block, with a unit
  // diagonal for each fixed node.
  std::vector<Eigen::Triplet<double>> bq, a;
  for (int k = 0; k < model.Q.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(model.Q, k); it; ++it) {
      const auto r = static_cast<std::size_t>(it.row());
      const auto c = static_cast<std::size_t>(it.col());
      if (fixed_[r]) {
        continue;
      }
      bq.emplace_back(it.row(), it.col(), B * it.value());
      if (!fixed_[c]) {
        a.emplace_back(it.row(), it.col(), dt * dt * B * it.value());
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    a.emplace_back(i, i, fixed_[static_cast<std::size_t>(i)] ? 1.0 : mass[i]);
  }
  Solver& s = *solver_;
  s.BQ_rows.resize(n, n);
  s.BQ_rows.setFromTriplets(bq.begin(), bq.end());
  s.A.resize(n, n);
  s.A.setFromTriplets(a.begin(), a.end());
  s.A_rows = s.A;
  s.inv_diagonal = s.A.diagonal().cwiseInverse();
  if (!(s.inv_diagonal.array() > 0.0).all() || !s.inv_diagonal.allFinite()) {
    throw std::invalid_argument("bending step: M + dt^2 B Q has a non-positive diagonal");
  }
  s.y = Solver::Rows::Zero(n, 3);
}

BendingStep::~BendingStep() = default;

int BendingStep::fallbacks() const {
  return solver_->fallbacks;
}

void BendingStep::velocityChange(const Eigen::MatrixX3d& X, const Eigen::MatrixX3d& V,
                                 const Eigen::MatrixX3d& dV_other, Eigen::MatrixX3d& dV) {
  Solver& s = *solver_;
  s.xv = X + dt_ * V;
  s.b.noalias() = s.BQ_rows * s.xv;
  s.b = mass_.asDiagonal() * dV_other - dt_ * s.b;
  s.solve();  // from the last step's y
  dV = s.y;
  dV -= dV_other;
  for (std::size_t i = 0; i < fixed_.size(); ++i) {
    if (fixed_[i]) {
      dV.row(static_cast<Eigen::Index>(i)).setZero();
    }
  }
}

}  // namespace armscye
