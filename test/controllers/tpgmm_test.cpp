#include "controllers/tpgmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "controllers/gmr.hpp"

namespace armscye {
namespace {

// Frame over [t, x, y]: rotation by `angle` in the plane, origin `o`; t unchanged.
TaskFrame planarFrame(double angle, const Eigen::Vector2d& o) {
  TaskFrame f{Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(3)};
  f.A.bottomRightCorner(2, 2) = Eigen::Rotation2Dd(angle).toRotationMatrix();
  f.b.tail(2) = o;
  return f;
}

// The classic TP-GMM task: start at frame 0 leaving along its x axis, end at frame 1 arriving
// along its x axis (a cubic Hermite curve between the two poses), t in [0, 1].
TpDemonstration hermiteDemo(const TaskFrame& f0, const TaskFrame& f1, int n = 100) {
  const Eigen::Vector2d p0 = f0.b.tail(2), p1 = f1.b.tail(2);
  const Eigen::Vector2d d0 = 0.6 * f0.A.block(1, 1, 2, 1), d1 = 0.6 * f1.A.block(1, 1, 2, 1);
  TpDemonstration demo;
  demo.frames = {f0, f1};
  demo.data.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
    const double h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
    demo.data.row(i) << t, (h00 * p0 + h10 * d0 + h01 * p1 + h11 * d1).transpose();
  }
  return demo;
}

std::vector<TpDemonstration> demos() {
  return {hermiteDemo(planarFrame(0.0, {0, 0}), planarFrame(0.3, {1.0, 0.5})),
          hermiteDemo(planarFrame(0.5, {0.1, -0.2}), planarFrame(-0.2, {1.2, 0.1})),
          hermiteDemo(planarFrame(-0.4, {-0.1, 0.1}), planarFrame(0.8, {0.8, 0.7})),
          hermiteDemo(planarFrame(0.2, {0.0, 0.3}), planarFrame(-0.6, {1.1, -0.3}))};
}

Eigen::MatrixXd reproduce(const TpGmm& m, const std::vector<TaskFrame>& frames,
                          const Eigen::VectorXd& t) {
  const Gmm g = reproduceTpGmm(m, frames);
  const auto model = makeGmr<>(g, {0});
  GmrWorkspace<> ws(model);
  Eigen::MatrixXd out(t.size(), 2);
  Eigen::VectorXd mean(2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    gmr(model, ws, t.segment(i, 1), mean);
    out.row(i) = mean.transpose();
  }
  return out;
}

GmmFitConfig fitConfig() {
  GmmFitConfig c;
  c.k = 8;
  c.reg_covar = 1e-4;  // noise-free curves: keep the per-frame Gaussians from collapsing
  c.seed = 1;
  return c;
}

TEST(TpGmm, ToFrameInvertsTheFrameMap) {
  const TaskFrame f = planarFrame(0.7, {0.3, -1.0});
  Eigen::MatrixXd xi = Eigen::MatrixXd::Random(5, 3);
  const Eigen::MatrixXd world = ((f.A * xi.transpose()).colwise() + f.b).transpose();
  EXPECT_LT((toFrame(f, world) - xi).cwiseAbs().maxCoeff(), 1e-12);
  TaskFrame singular = f;
  singular.A.setZero();
  EXPECT_THROW(toFrame(singular, world), std::invalid_argument);
}

TEST(TpGmm, ProductOfGaussians) {
  Gmm g;
  g.weights = Eigen::VectorXd::Ones(1);
  g.means = Eigen::RowVector3d(0.1, 0.2, 0.3);
  g.covariances = {Eigen::Vector3d(0.5, 0.2, 0.1).asDiagonal()};
  const TpGmm two{{g, g}};
  const TaskFrame id = planarFrame(0.0, {0, 0});
  const Gmm same = reproduceTpGmm(two, {id, id});
  EXPECT_LT((same.means - g.means).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((same.covariances[0] - 0.5 * g.covariances[0]).cwiseAbs().maxCoeff(), 1e-12);
  // Two frames shifted apart along x with equal covariances: the fused mean is the midpoint.
  const Gmm mid = reproduceTpGmm(two, {planarFrame(0.0, {1, 0}), planarFrame(0.0, {3, 0})});
  EXPECT_NEAR(mid.means(0, 1), 2.0 + 0.2, 1e-12);
  EXPECT_NEAR(mid.means(0, 2), 0.3, 1e-12);
  EXPECT_THROW(reproduceTpGmm(two, {id}), std::invalid_argument);
}

TEST(TpGmm, ReproducesATrainingDemonstration) {
  const std::vector<TpDemonstration> d = demos();
  const TpGmmFitResult r = fitTpGmm(d, fitConfig());
  ASSERT_EQ(r.model.numFrames(), 2);
  EXPECT_NO_THROW(validateTpGmm(r.model));
  for (std::size_t m = 0; m < d.size(); ++m) {
    const Eigen::MatrixXd x = reproduce(r.model, d[m].frames, d[m].data.col(0));
    // The ends are fixed by one frame each; the middle depends on both frames nonlinearly
    // (their rotations), which four demonstrations only approximate.
    EXPECT_LT((x.row(0) - d[m].data.row(0).tail(2)).norm(), 0.01) << m;
    EXPECT_LT((x.bottomRows(1) - d[m].data.bottomRows(1).rightCols(2)).norm(), 0.01) << m;
    const double rms = std::sqrt((x - d[m].data.rightCols(2)).rowwise().squaredNorm().mean());
    EXPECT_LT(rms, 0.07) << m;
  }
}

TEST(TpGmm, AdaptsWhenTheFramesMove) {
  const TpGmmFitResult r = fitTpGmm(demos(), fitConfig());
  // New frames outside the training set: the path starts at the new frame 0, ends at the new
  // frame 1 and stays close to the Hermite curve between them.
  const TpDemonstration target =
      hermiteDemo(planarFrame(-0.2, {0.5, 1.0}), planarFrame(0.4, {1.7, 1.2}));
  const Eigen::MatrixXd x = reproduce(r.model, target.frames, target.data.col(0));
  EXPECT_LT((x.row(0) - target.data.row(0).tail(2)).norm(), 0.015);
  EXPECT_LT((x.bottomRows(1) - target.data.bottomRows(1).rightCols(2)).norm(), 0.015);
  const double rms = std::sqrt((x - target.data.rightCols(2)).rowwise().squaredNorm().mean());
  EXPECT_LT(rms, 0.1);
  // Moving both frames rigidly moves the path rigidly.
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(0.9).toRotationMatrix();
  std::vector<TaskFrame> moved = target.frames;
  for (TaskFrame& f : moved) {
    f.A.bottomRightCorner(2, 2) = rot * f.A.bottomRightCorner(2, 2);
    f.b.tail(2) = rot * f.b.tail(2) + Eigen::Vector2d(-2.0, 0.5);
  }
  const Eigen::MatrixXd y = reproduce(r.model, moved, target.data.col(0));
  const Eigen::MatrixXd expected =
      ((rot * x.transpose()).colwise() + Eigen::Vector2d(-2.0, 0.5)).transpose();
  EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(TpGmm, BicAndDeterminism) {
  const std::vector<TpDemonstration> d = demos();
  const TpGmmBicSelection sel = selectTpGmmByBic(d, 2, 5, fitConfig());
  EXPECT_EQ(sel.best.fit.k_used, sel.k[static_cast<std::size_t>(sel.best_index)]);
  EXPECT_EQ(sel.k.size(), 4u);
  EXPECT_EQ(tpGmmParameterCount(3, 2, 3), 2 + 2 * 3 * (3 + 6));
  GmmFitConfig c = fitConfig();
  c.reg_covar = 1e-12;  // the diagonal regulariser is outside EM's monotonicity guarantee
  c.k = 4;
  const TpGmmFitResult a = fitTpGmm(d, c);
  const TpGmmFitResult b = fitTpGmm(d, c);
  EXPECT_EQ(a.model.frames[1].means, b.model.frames[1].means);
  for (std::size_t i = 1; i < a.fit.log_likelihood_history.size(); ++i) {
    EXPECT_GE(a.fit.log_likelihood_history[i], a.fit.log_likelihood_history[i - 1] - 1e-10);
  }
}

TEST(TpGmm, RejectsInconsistentDemonstrations) {
  std::vector<TpDemonstration> d = demos();
  d[1].frames.pop_back();
  EXPECT_THROW(fitTpGmm(d, fitConfig()), std::invalid_argument);
  EXPECT_THROW(fitTpGmm({}, fitConfig()), std::invalid_argument);
  TpGmm bad = fitTpGmm(demos(), fitConfig()).model;
  bad.frames[1].weights = bad.frames[1].weights.reverse().eval();
  if (bad.frames[1].weights != bad.frames[0].weights) {
    EXPECT_THROW(validateTpGmm(bad), std::invalid_argument);
  }
}

}  // namespace
}  // namespace armscye
