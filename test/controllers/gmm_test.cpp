#include "controllers/gmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <random>

namespace armscye {
namespace {

// Samples from a known mixture (weights, means, covariances) with a fixed seed.
Eigen::MatrixXd sampleMixture(const Gmm& g, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uni;
  Eigen::MatrixXd x(n, g.dimension());
  for (int i = 0; i < n; ++i) {
    double u = uni(rng);
    int k = 0;
    while (k + 1 < g.numComponents() && u > g.weights(k))
      u -= g.weights(k++);
    const Eigen::MatrixXd l = g.covariances[static_cast<std::size_t>(k)].llt().matrixL();
    Eigen::VectorXd z(g.dimension());
    for (int j = 0; j < g.dimension(); ++j)
      z(j) = normal(rng);
    x.row(i) = (g.means.row(k).transpose() + l * z).transpose();
  }
  return x;
}

Gmm threeClusters() {
  Gmm g;
  g.weights = Eigen::Vector3d(0.2, 0.3, 0.5);
  g.means.resize(3, 2);
  g.means << 0, 0, 5, 0, 0, 6;
  Eigen::Matrix2d a, b, c;
  a << 0.5, 0.2, 0.2, 0.3;
  b << 0.2, 0.0, 0.0, 0.6;
  c << 0.4, -0.15, -0.15, 0.25;
  g.covariances = {a, b, c};
  return g;
}

TEST(Gmm, EmNeverDecreasesLogLikelihood) {
  const Eigen::MatrixXd x = sampleMixture(threeClusters(), 1500, 1);
  for (int k : {2, 3, 5}) {
    GmmFitConfig c;
    c.k = k;
    c.tol = 0.0;  // run all iterations
    c.max_iter = 60;
    const GmmFitResult r = fitGmm(x, c);
    ASSERT_EQ(r.reseeded_components, 0);
    ASSERT_GE(r.log_likelihood_history.size(), 2u);
    for (std::size_t i = 1; i < r.log_likelihood_history.size(); ++i) {
      EXPECT_GE(r.log_likelihood_history[i], r.log_likelihood_history[i - 1] - 1e-10)
          << "K " << k << " iteration " << i;
    }
    EXPECT_NEAR(r.log_likelihood, logLikelihood(r.model, x), 1e-6 * std::abs(r.log_likelihood));
  }
}

TEST(Gmm, RecoversWellSeparatedClusters) {
  const Gmm truth = threeClusters();
  const Eigen::MatrixXd x = sampleMixture(truth, 6000, 2);
  GmmFitConfig c;
  c.k = 3;
  const GmmFitResult r = fitGmm(x, c);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.k_used, 3);
  for (int t = 0; t < 3; ++t) {
    Eigen::Index k = 0;
    (r.model.means.rowwise() - truth.means.row(t)).rowwise().squaredNorm().minCoeff(&k);
    EXPECT_LT((r.model.means.row(k) - truth.means.row(t)).norm(), 0.05) << t;
    EXPECT_NEAR(r.model.weights(k), truth.weights(t), 0.02) << t;
    EXPECT_LT((r.model.covariances[static_cast<std::size_t>(k)] -
               truth.covariances[static_cast<std::size_t>(t)])
                  .cwiseAbs()
                  .maxCoeff(),
              0.05)
        << t;
  }
}

TEST(Gmm, BicPicksTheTrueK) {
  const Eigen::MatrixXd x = sampleMixture(threeClusters(), 1500, 3);
  const BicSelection sel = selectByBic(x, 1, 6);
  ASSERT_EQ(sel.k.size(), 6u);
  EXPECT_EQ(sel.k[static_cast<std::size_t>(sel.best_index)], 3);
  EXPECT_EQ(sel.best.k_used, 3);
  EXPECT_NEAR(sel.bic[2], bic(sel.log_likelihood[2], gmmParameterCount(3, 2), 1500), 1e-9);
}

// Six well-separated clusters searched only up to K = 3: BIC still falls at the edge. Without a
// limit the choice is flagged as sitting on the edge; with one the search goes on until BIC rises
// and finds the six.
TEST(Gmm, BicOnTheSearchEdgeIsFlaggedAndWidened) {
  Gmm truth;
  truth.weights = Eigen::VectorXd::Constant(6, 1.0 / 6.0);
  truth.means.resize(6, 2);
  for (int k = 0; k < 6; ++k) {
    truth.means.row(k) << 8.0 * k, (k % 2) * 8.0;
    truth.covariances.push_back(Eigen::Matrix2d::Identity() * 0.3);
  }
  const Eigen::MatrixXd x = sampleMixture(truth, 1800, 5);

  const BicSelection edge = selectByBic(x, 1, 3);
  EXPECT_EQ(edge.k.back(), 3);
  EXPECT_EQ(edge.k[static_cast<std::size_t>(edge.best_index)], 3);
  EXPECT_TRUE(edge.at_upper_edge);
  EXPECT_FALSE(edge.widened);

  const BicSelection wide = selectByBic(x, 1, 3, {}, 12);
  EXPECT_TRUE(wide.widened);
  EXPECT_FALSE(wide.at_upper_edge);
  EXPECT_EQ(wide.k_max_requested, 3);
  EXPECT_EQ(wide.k[static_cast<std::size_t>(wide.best_index)], 6);
  EXPECT_EQ(wide.k.back(), 7);  // stops at the first K whose BIC is higher
  // A search whose minimum is inside the range is neither widened nor on the edge.
  const BicSelection inside = selectByBic(x, 1, 9, {}, 12);
  EXPECT_FALSE(inside.widened);
  EXPECT_FALSE(inside.at_upper_edge);
  EXPECT_EQ(inside.k.size(), 9u);
}

TEST(Gmm, ParameterCountAndBic) {
  EXPECT_EQ(gmmParameterCount(1, 1), 2);
  EXPECT_EQ(gmmParameterCount(8, 4), 8 * 10 + 8 * 4 + 7);
  EXPECT_DOUBLE_EQ(bic(-10.0, 5, 100), 20.0 + 5.0 * std::log(100.0));
}

TEST(Gmm, SameSeedSameModel) {
  const Eigen::MatrixXd x = sampleMixture(threeClusters(), 800, 4);
  GmmFitConfig c;
  c.k = 4;
  c.n_init = 3;
  c.seed = 17;
  const GmmFitResult a = fitGmm(x, c);
  const GmmFitResult b = fitGmm(x, c);
  EXPECT_EQ(a.model.means, b.model.means);
  EXPECT_EQ(a.model.weights, b.model.weights);
  EXPECT_EQ(a.log_likelihood_history, b.log_likelihood_history);
}

TEST(Gmm, MoreInitsNeverWorse) {
  const Eigen::MatrixXd x = sampleMixture(threeClusters(), 800, 5);
  GmmFitConfig c;
  c.k = 6;
  const double one = fitGmm(x, c).log_likelihood;
  c.n_init = 4;
  EXPECT_GE(fitGmm(x, c).log_likelihood, one - 1e-9);
}

// Four separated clusters, one of them broad and heavy: from some k-means++ starts plain EM
// ends with two components sharing the broad cluster and one covering two small ones.
Eigen::MatrixXd fourClusters(unsigned seed) {
  Gmm g;
  g.weights = Eigen::Vector4d(0.55, 0.15, 0.15, 0.15);
  g.means.resize(4, 2);
  g.means << 0, 0, 6, 0, 7.5, 0, 0, 8;
  const Eigen::Matrix2d broad = Eigen::Vector2d(2.0, 1.5).asDiagonal();
  const Eigen::Matrix2d small = 0.05 * Eigen::Matrix2d::Identity();
  g.covariances = {broad, small, small, small};
  return sampleMixture(g, 1200, seed);
}

TEST(Gmm, SplitMergeNeverWorseAndEscapesLocalOptima) {
  const Eigen::MatrixXd x = fourClusters(8);
  int escaped = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    GmmFitConfig c;
    c.k = 4;
    c.seed = seed;
    c.split_merge_candidates = 0;
    const GmmFitResult plain = fitGmm(x, c);
    EXPECT_EQ(plain.split_merge_moves, 0);
    c.split_merge_candidates = 5;
    const GmmFitResult sm = fitGmm(x, c);
    EXPECT_GE(sm.log_likelihood, plain.log_likelihood - 1e-9) << seed;
    EXPECT_NEAR(sm.log_likelihood, logLikelihood(sm.model, x), 1e-6 * std::abs(sm.log_likelihood));
    for (std::size_t i = 1; i < sm.log_likelihood_history.size(); ++i) {
      EXPECT_GE(sm.log_likelihood_history[i], sm.log_likelihood_history[i - 1] - 1e-10) << seed;
    }
    EXPECT_NO_THROW(validateGmm(sm.model));
    if (sm.split_merge_moves > 0 && sm.log_likelihood > plain.log_likelihood + 1.0)
      ++escaped;
    const GmmFitResult again = fitGmm(x, c);  // same seed, same model
    EXPECT_EQ(again.model.means, sm.model.means);
    EXPECT_EQ(again.split_merge_moves, sm.split_merge_moves);
  }
  EXPECT_GT(escaped, 0);
}

TEST(Gmm, MoreInitsNeverWorseWithAndWithoutSplitMerge) {
  const Eigen::MatrixXd x = fourClusters(9);
  for (int candidates : {0, 5}) {
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
      GmmFitConfig c;
      c.k = 4;
      c.seed = seed;
      c.split_merge_candidates = candidates;
      const double one = fitGmm(x, c).log_likelihood;
      c.n_init = 5;  // init 0 is the single init above: the best of five keeps it or better
      EXPECT_GE(fitGmm(x, c).log_likelihood, one - 1e-9) << candidates << " " << seed;
    }
  }
}

TEST(Gmm, IdenticalPointsReduceKWithoutNan) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Constant(50, 3, 0.7);
  GmmFitConfig c;
  c.k = 4;
  const GmmFitResult r = fitGmm(x, c);
  EXPECT_EQ(r.k_used, 1);
  EXPECT_EQ(r.duplicate_points, 49);
  EXPECT_FALSE(r.events.empty());
  EXPECT_TRUE(std::isfinite(r.log_likelihood));
  EXPECT_TRUE(r.model.means.allFinite());
  EXPECT_NO_THROW(validateGmm(r.model));
}

TEST(Gmm, FewerPointsThanK) {
  Eigen::MatrixXd x(3, 2);
  x << 0, 0, 1, 0, 1, 0;  // two distinct points
  GmmFitConfig c;
  c.k = 5;
  const GmmFitResult r = fitGmm(x, c);
  EXPECT_EQ(r.k_requested, 5);
  EXPECT_EQ(r.k_used, 2);
  EXPECT_EQ(r.duplicate_points, 1);
  EXPECT_TRUE(std::isfinite(r.log_likelihood));
  EXPECT_NO_THROW(validateGmm(r.model));
}

TEST(Gmm, ClusteredDuplicatesAndOutliersStayFinite) {
  // Many exact duplicates plus a far outlier: the collapse onto one point is bounded by the
  // regulariser, nothing becomes NaN.
  Eigen::MatrixXd x(41, 2);
  for (int i = 0; i < 40; ++i)
    x.row(i) << (i % 4), (i % 4 == 0 ? 0.0 : 1.0);
  x.row(40) << 1e6, -1e6;
  GmmFitConfig c;
  c.k = 6;
  const GmmFitResult r = fitGmm(x, c);
  EXPECT_LE(r.k_used, 5);
  EXPECT_TRUE(std::isfinite(r.log_likelihood));
  EXPECT_TRUE(r.model.means.allFinite());
  for (double v : r.log_likelihood_history)
    EXPECT_TRUE(std::isfinite(v));
}

TEST(Gmm, FarPointsDoNotUnderflow) {
  Gmm g;
  g.weights = Eigen::Vector2d(0.5, 0.5);
  g.means = Eigen::Matrix2d::Identity();
  g.covariances = {Eigen::Matrix2d::Identity() * 1e-4, Eigen::Matrix2d::Identity() * 1e-4};
  Eigen::MatrixXd x(1, 2);
  x << 100.0, 100.0;
  const double ld = logDensity(g, x)(0);
  EXPECT_TRUE(std::isfinite(ld));
  // Dominated by the nearer component: log(0.5) - ln(2 pi 1e-4) - d^2 / (2e-4).
  const double d2 = 99.0 * 99.0 + 100.0 * 100.0;
  EXPECT_NEAR(ld, std::log(0.5) - std::log(2 * M_PI * 1e-4) - d2 / 2e-4, 1e-6 * std::abs(ld));
}

TEST(Gmm, ValidateRejectsBadModels) {
  Gmm g = threeClusters();
  EXPECT_NO_THROW(validateGmm(g));
  Gmm bad = g;
  bad.covariances[1](0, 0) = -1.0;
  EXPECT_THROW(validateGmm(bad), std::invalid_argument);
  bad = g;
  bad.weights(0) = 0.9;
  EXPECT_THROW(validateGmm(bad), std::invalid_argument);
  bad = g;
  bad.covariances.pop_back();
  EXPECT_THROW(validateGmm(bad), std::invalid_argument);
  bad = g;
  bad.covariances[0](0, 1) += 0.1;
  EXPECT_THROW(validateGmm(bad), std::invalid_argument);
}

TEST(Gmm, BadInputThrows) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(10, 2);
  x(3, 1) = NAN;
  EXPECT_THROW(fitGmm(x), std::invalid_argument);
  EXPECT_THROW(fitGmm(Eigen::MatrixXd(0, 2)), std::invalid_argument);
  GmmFitConfig c;
  c.k = 0;
  EXPECT_THROW(fitGmm(Eigen::MatrixXd::Random(10, 2), c), std::invalid_argument);
  EXPECT_THROW(selectByBic(Eigen::MatrixXd::Random(10, 2), 3, 2), std::invalid_argument);
  c.k = 2;
  c.kmeans_n_init = 0;
  EXPECT_THROW(fitGmm(Eigen::MatrixXd::Random(10, 2), c), std::invalid_argument);
  c.kmeans_n_init = 1;
  c.split_merge_candidates = -1;
  EXPECT_THROW(fitGmm(Eigen::MatrixXd::Random(10, 2), c), std::invalid_argument);
}

TEST(Gmm, KmeansRestartsAreDeterministicAndRecoverClusters) {
  const Gmm truth = threeClusters();
  const Eigen::MatrixXd x = sampleMixture(truth, 1500, 6);
  GmmFitConfig c;
  c.k = 3;
  c.kmeans_n_init = 10;  // scikit-learn's KMeans default
  c.seed = 3;
  const GmmFitResult a = fitGmm(x, c);
  const GmmFitResult b = fitGmm(x, c);
  EXPECT_EQ(a.model.means, b.model.means);
  EXPECT_EQ(a.log_likelihood_history, b.log_likelihood_history);
  EXPECT_TRUE(a.converged);
  for (int t = 0; t < 3; ++t) {
    EXPECT_LT((a.model.means.rowwise() - truth.means.row(t)).rowwise().norm().minCoeff(), 0.1) << t;
  }
}

}  // namespace
}  // namespace armscye
