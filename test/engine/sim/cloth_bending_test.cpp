#include "engine/sim/cloth_bending.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include "engine/sim/material_response.hpp"

namespace armscye {
namespace {

Eigen::MatrixX3d positions(const std::vector<Eigen::Vector3d>& p) {
  Eigen::MatrixX3d X(static_cast<Eigen::Index>(p.size()), 3);
  for (std::size_t i = 0; i < p.size(); ++i) {
    X.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
  }
  return X;
}

// The flat strip rolled onto a cylinder of radius R whose axis lies at `angle` to the strip's
// length in its plane (an isometry: lengths and angles kept).
Eigen::MatrixX3d rolled(const GarmentMesh& flat, double R, double angle) {
  Eigen::MatrixX3d X(static_cast<Eigen::Index>(flat.vertices.size()), 3);
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  for (std::size_t i = 0; i < flat.vertices.size(); ++i) {
    const Eigen::Vector3d& p = flat.vertices[i];
    const double u = c * p.x() + s * p.y();   // across the axis
    const double v = -s * p.x() + c * p.y();  // along it
    X.row(static_cast<Eigen::Index>(i)) << R * std::sin(u / R), v, R * (1.0 - std::cos(u / R));
  }
  return X;
}

TEST(ClothBending, FlatSheetHasNoEnergyAndNoForceInAnyPose) {
  const GarmentMesh strip = makeFabricStrip(0.0, 0.12, 0.06, 0.01);
  const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  T.translation() << 0.3, -1.0, 2.0;
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : strip.vertices) {
    moved.push_back(T * p);
  }
  const Eigen::MatrixX3d X = positions(moved);
  const double B = 1e-5;
  // Against a gentle bend (R = 1 m) of the same sheet: zero up to round-off of metre offsets.
  const double gentle = bendingEnergy(model, B, rolled(strip, 1.0, 0.0));
  EXPECT_LT(bendingEnergy(model, B, X), 1e-6 * gentle);
  EXPECT_LT(bendingForces(model, B, X).cwiseAbs().maxCoeff(),
            1e-6 * bendingForces(model, B, rolled(strip, 1.0, 0.0)).cwiseAbs().maxCoeff());
  EXPECT_GT(model.fitted_vertices, 0);
}

// A plate bent to curvature 1/R stores B / (2 R^2) per area, whatever the direction of the bend
// on the grid (square cells with alternating diagonals, as the sleeves) and whatever the pose.
TEST(ClothBending, RolledStripStoresThePlateEnergyInEveryDirection) {
  const double B = 1e-5;
  const double R = 0.05;
  const GarmentMesh strip = makeFabricStrip(0.0, 0.16, 0.16, 0.004);
  const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
  const double plate = 0.5 * B / (R * R) * meshArea(strip);
  for (double angle : {0.0, std::numbers::pi / 4.0, std::numbers::pi / 2.0, 0.3}) {
    const double E = bendingEnergy(model, B, rolled(strip, R, angle));
    EXPECT_NEAR(E / plate, 1.0, 0.03) << "bend at " << angle << " rad to the strip";
  }
  // Coarser grid, same plate (the edges' share carried by the vertices inside).
  const GarmentMesh coarse = makeFabricStrip(0.0, 0.16, 0.16, 0.016);
  const BendingModel coarse_model = makeBendingModel(coarse.vertices, coarse.triangles);
  EXPECT_NEAR(bendingEnergy(coarse_model, B, rolled(coarse, R, 0.0)) / plate, 1.0, 0.06);
  // Rigid motion of the rolled strip: same energy.
  Eigen::MatrixX3d X = rolled(strip, R, 0.3);
  const Eigen::Matrix3d Rm = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0, 1, 1).normalized()).matrix();
  const Eigen::MatrixX3d Y = (X * Rm.transpose()).rowwise() + Eigen::RowVector3d(1, 2, 3);
  EXPECT_NEAR(bendingEnergy(model, B, Y), bendingEnergy(model, B, X),
              1e-6 * bendingEnergy(model, B, X));
}

// A saddle z = k (u^2 - v^2) / 2 stores B k^2 per area (|Hessian|^2 = 2 k^2): a plate of no
// Poisson effect. The Laplacian form (kappa_1 + kappa_2)^2 would store nothing, and a clamped
// strip under it curls its edges up and sags twice as far.
TEST(ClothBending, SaddleIsNotFree) {
  const double B = 1e-5;
  const double k = 10.0;  // [1/m]
  const GarmentMesh strip = makeFabricStrip(-0.08, 0.08, 0.16, 0.004);
  const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
  Eigen::MatrixX3d X = positions(strip.vertices);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    X(i, 2) = 0.5 * k * (X(i, 0) * X(i, 0) - X(i, 1) * X(i, 1));
  }
  EXPECT_NEAR(bendingEnergy(model, B, X) / (B * k * k * meshArea(strip)), 1.0, 0.03);
}

// The linear static deflection of a clamped strip under its weight against beam theory,
// w l^4 / (8 B): the grid's error shrinks as it is refined (the root's curvature is smeared over
// a cell, a hinge of about a cell's length).
TEST(ClothBending, ClampedStripConvergesToBeamTheory) {
  const double B = 1e-3;
  const double rho = 0.175;
  double last_ratio = 1e9;
  for (double h : {0.015, 0.009, 0.0045}) {
    const GarmentMesh strip = makeFabricStrip(-0.03, 0.06, 0.05, h);
    const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
    const auto n = static_cast<Eigen::Index>(strip.vertices.size());
    std::vector<Eigen::Index> free_index(static_cast<std::size_t>(n), -1);
    Eigen::Index free_count = 0;
    double clamp_x = -1.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double x = strip.vertices[static_cast<std::size_t>(i)].x();
      if (x > 1e-9) {
        free_index[static_cast<std::size_t>(i)] = free_count++;
      } else {
        clamp_x = std::max(clamp_x, x);
      }
    }
    std::vector<Eigen::Triplet<double>> t;
    for (int c = 0; c < model.Q.outerSize(); ++c) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(model.Q, c); it; ++it) {
        const Eigen::Index r = free_index[static_cast<std::size_t>(it.row())];
        const Eigen::Index q = free_index[static_cast<std::size_t>(it.col())];
        if (r >= 0 && q >= 0) {
          t.emplace_back(r, q, B * it.value());
        }
      }
    }
    Eigen::SparseMatrix<double> K(free_count, free_count);
    K.setFromTriplets(t.begin(), t.end());
    Eigen::VectorXd f = Eigen::VectorXd::Zero(free_count);
    for (const auto& tri : strip.triangles) {
      const double a = 0.5 * (strip.vertices[static_cast<std::size_t>(tri[1])] -
                              strip.vertices[static_cast<std::size_t>(tri[0])])
                                 .cross(strip.vertices[static_cast<std::size_t>(tri[2])] -
                                        strip.vertices[static_cast<std::size_t>(tri[0])])
                                 .norm();
      for (int v : tri) {
        const Eigen::Index r = free_index[static_cast<std::size_t>(v)];
        if (r >= 0) {
          f[r] -= 9.81 * rho * a / 3.0;
        }
      }
    }
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solve(K);
    const double sag = -solve.solve(f).minCoeff();
    const double l = 0.06 - clamp_x;
    const double ratio = sag / (9.81 * rho * std::pow(l, 4) / (8.0 * B));
    EXPECT_GT(ratio, 1.0) << h;  // softer, never stiffer, than the continuum
    EXPECT_LT(ratio, last_ratio) << h;
    last_ratio = ratio;
  }
  EXPECT_LT(last_ratio, 1.3);
}

TEST(ClothBending, ForcesAreTheEnergysNegativeGradient) {
  const GarmentMesh strip = makeFabricStrip(0.0, 0.08, 0.05, 0.01);
  const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
  const double B = 2e-5;
  const Eigen::MatrixX3d X = rolled(strip, 0.04, 0.2);
  const Eigen::MatrixX3d F = bendingForces(model, B, X);
  const double h = 1e-6;
  for (Eigen::Index i : {Eigen::Index{0}, X.rows() / 2, X.rows() - 1}) {
    for (int c = 0; c < 3; ++c) {
      Eigen::MatrixX3d Xp = X, Xm = X;
      Xp(i, c) += h;
      Xm(i, c) -= h;
      const double dE = (bendingEnergy(model, B, Xp) - bendingEnergy(model, B, Xm)) / (2 * h);
      EXPECT_NEAR(F(i, c), -dE, 1e-6 * std::max(1.0, std::abs(dE)) + 1e-9) << i << "," << c;
    }
  }
}

// Backward Euler on the linear force: a rolled strip let go without gravity unrolls without
// gaining energy at a step far past the explicit limit (1/100 s on a 5 mm grid), keeps its
// momentum, and a fixed node does not move.
TEST(ClothBending, ImplicitStepIsStableKeepsMomentumAndHoldsFixedNodes) {
  const GarmentMesh strip = makeFabricStrip(0.0, 0.10, 0.05, 0.005);
  const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
  const double B = 1e-5;
  const Eigen::Index n = static_cast<Eigen::Index>(strip.vertices.size());
  const Eigen::VectorXd mass = Eigen::VectorXd::Constant(n, 0.175 * meshArea(strip) / n);
  const double dt = 0.01;
  BendingStep step(model, B, mass, dt);
  Eigen::MatrixX3d X = rolled(strip, 0.03, 0.0);
  Eigen::MatrixX3d V = Eigen::MatrixX3d::Zero(n, 3);
  Eigen::MatrixX3d dV;
  double total = bendingEnergy(model, B, X);
  const double start = total;
  for (int k = 0; k < 200; ++k) {
    step.velocityChange(X, V, Eigen::MatrixX3d::Zero(n, 3), dV);
    // Momentum: kept up to the iterative solve's tolerance.
    ASSERT_LE((mass.transpose() * dV).norm(),
              1e-5 * (mass.asDiagonal() * dV.rowwise().norm()).sum() + 1e-18)
        << "step " << k;
    V += dV;
    X += dt * V;
    const double kinetic = 0.5 * (mass.asDiagonal() * V.rowwise().squaredNorm()).sum();
    const double now = bendingEnergy(model, B, X) + kinetic;
    ASSERT_LE(now, total + 1e-9 * start) << "step " << k;
    total = now;
  }
  EXPECT_LT(bendingEnergy(model, B, X), 0.5 * start);  // it does unroll

  Eigen::VectorXd pinned = mass;
  pinned[0] = 0.0;
  BendingStep held(model, B, pinned, dt);
  held.velocityChange(rolled(strip, 0.03, 0.0), Eigen::MatrixX3d::Zero(n, 3),
                      Eigen::MatrixX3d::Zero(n, 3), dV);
  EXPECT_EQ(dV.row(0).norm(), 0.0);
  EXPECT_GT(dV.rowwise().norm().maxCoeff(), 0.0);
}

// The iterative solve against a direct one of the same backward-Euler system, with gravity and
// a fixed node, at the scene's step.
TEST(ClothBending, StepSolvesTheBackwardEulerSystem) {
  const GarmentMesh strip = makeFabricStrip(0.0, 0.10, 0.05, 0.008);
  const BendingModel model = makeBendingModel(strip.vertices, strip.triangles);
  const auto n = static_cast<Eigen::Index>(strip.vertices.size());
  const double B = 2e-5;
  const double dt = 1.0 / 400.0;
  Eigen::VectorXd mass = Eigen::VectorXd::Constant(n, 0.175 * meshArea(strip) / n);
  mass[0] = 0.0;
  BendingStep step(model, B, mass, dt);
  const Eigen::MatrixX3d X = rolled(strip, 0.04, 0.3);
  const Eigen::MatrixX3d V = 0.01 * Eigen::MatrixX3d::Ones(n, 3);
  Eigen::MatrixX3d G = Eigen::MatrixX3d::Zero(n, 3);
  for (Eigen::Index i = 1; i < n; ++i) {
    G(i, 2) = -9.81 * dt;
  }
  Eigen::MatrixX3d dV;
  step.velocityChange(X, V, G, dV);
  // Direct: the free block of (M + dt^2 B Q) (dV + G) = M G - dt B Q (X + dt V).
  const Eigen::Index f = n - 1;
  const Eigen::SparseMatrix<double> Qf = model.Q.bottomRightCorner(f, f);
  Eigen::SparseMatrix<double> A = dt * dt * B * Qf;
  for (Eigen::Index i = 0; i < f; ++i) {
    A.coeffRef(i, i) += mass[i + 1];
  }
  const Eigen::MatrixX3d rhs =
      (mass.asDiagonal() * G - dt * B * (model.Q * (X + dt * V))).bottomRows(f);
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> direct(A);
  const Eigen::MatrixX3d expected = direct.solve(rhs) - G.bottomRows(f);
  EXPECT_EQ(dV.row(0).norm(), 0.0);
  EXPECT_LT((dV.bottomRows(f) - expected).norm(), 1e-5 * expected.norm());
  EXPECT_EQ(step.fallbacks(), 0);
}

TEST(ClothBending, BadInputIsAnError) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
  EXPECT_THROW(makeBendingModel(p, {{0, 1, 7}}), std::invalid_argument);
  EXPECT_THROW(makeBendingModel(p, {{0, 1, 3}}), std::invalid_argument);  // collinear
  const BendingModel model = makeBendingModel(p, {{0, 1, 2}});
  EXPECT_THROW(BendingStep(model, 1e-5, Eigen::VectorXd::Ones(3), 0.01), std::invalid_argument);
  EXPECT_THROW(BendingStep(model, 0.0, Eigen::VectorXd::Ones(4), 0.01), std::invalid_argument);
  EXPECT_THROW(BendingStep(model, 1e-5, -Eigen::VectorXd::Ones(4), 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
