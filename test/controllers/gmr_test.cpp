// Eigen's own heap use goes through malloc, not operator new: with EIGEN_RUNTIME_NO_MALLOC it
// checks each allocation against set_is_malloc_allowed(), and this eigen_assert counts the
// violations instead of aborting (it must come before the first Eigen include).
#include <atomic>
namespace {
std::atomic<long> g_eigen_violations{0};
}
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)     \
  do {                      \
    if (!(x))               \
      ++g_eigen_violations; \
  } while (false)

#include "controllers/gmr.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

// Counts heap allocations so the per-query path can be shown allocation free.
namespace {
std::atomic<long> g_allocations{0};
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop
#include "test/nothrow_new.hpp"

namespace armscye {
namespace {

Eigen::MatrixXd randomSpd(int d, std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::MatrixXd a(d, d);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j)
      a(i, j) = n(rng);
  return a * a.transpose() + 0.2 * Eigen::MatrixXd::Identity(d, d);
}

Gmm randomGmm(int k, int d, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.2, 1.0);
  Gmm g;
  g.weights.resize(k);
  g.means.resize(k, d);
  for (int i = 0; i < k; ++i) {
    g.weights(i) = u(rng);
    for (int j = 0; j < d; ++j)
      g.means(i, j) = 3.0 * (u(rng) - 0.6);
    g.covariances.push_back(randomSpd(d, rng));
  }
  g.weights /= g.weights.sum();
  return g;
}

TEST(Gmr, SingleGaussianEqualsBruteForceConditioning) {
  const Gmm g = randomGmm(1, 5, 1);
  const std::vector<int> in = {3, 0};
  const Eigen::VectorXd x = Eigen::Vector2d(0.3, -0.4);
  const GmrPrediction p = gmr(g, in, x);
  // Conditioning via the precision matrix: Sigma_O|I = (Lambda_OO)^-1,
  // mu_O|I = mu_O - Lambda_OO^-1 Lambda_OI (x - mu_I).
  const Eigen::MatrixXd lambda = g.covariances[0].inverse();
  const std::vector<int> out = {1, 2, 4};
  Eigen::MatrixXd l_oo(3, 3), l_oi(3, 2);
  Eigen::VectorXd mu_o(3), mu_i(2);
  for (int a = 0; a < 3; ++a) {
    mu_o(a) = g.means(0, out[a]);
    for (int b = 0; b < 3; ++b)
      l_oo(a, b) = lambda(out[a], out[b]);
    for (int b = 0; b < 2; ++b)
      l_oi(a, b) = lambda(out[a], in[b]);
  }
  for (int b = 0; b < 2; ++b)
    mu_i(b) = g.means(0, in[b]);
  const Eigen::MatrixXd cov = l_oo.inverse();
  const Eigen::VectorXd mean = mu_o - cov * l_oi * (x - mu_i);
  EXPECT_LT((p.mean - mean).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((p.covariance - cov).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Gmr, MixtureMatchesDirectFormula) {
  const Gmm g = randomGmm(4, 4, 2);
  const std::vector<int> in = {1, 2};
  const std::vector<int> out = {0, 3};
  for (const Eigen::Vector2d& x :
       {Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(-1.0, 2.0), Eigen::Vector2d(30.0, -40.0)}) {
    const GmrPrediction p = gmr(g, in, x);
    // Direct evaluation: h_k from the Gaussian density, then the mixture moments
    // E[y] and E[y y^T] - E[y] E[y]^T.
    std::vector<double> logw;
    std::vector<Eigen::VectorXd> mk;
    std::vector<Eigen::MatrixXd> sk;
    for (int k = 0; k < 4; ++k) {
      const Eigen::MatrixXd& s = g.covariances[static_cast<std::size_t>(k)];
      Eigen::Matrix2d sii, soi, soo;
      Eigen::Vector2d mi, mo;
      for (int a = 0; a < 2; ++a) {
        mi(a) = g.means(k, in[a]);
        mo(a) = g.means(k, out[a]);
        for (int b = 0; b < 2; ++b) {
          sii(a, b) = s(in[a], in[b]);
          soi(a, b) = s(out[a], in[b]);
          soo(a, b) = s(out[a], out[b]);
        }
      }
      const Eigen::Vector2d dv = x - mi;
      logw.push_back(std::log(g.weights(k)) - std::log(2 * M_PI) -
                     0.5 * std::log(sii.determinant()) - 0.5 * dv.dot(sii.inverse() * dv));
      mk.push_back(mo + soi * sii.inverse() * dv);
      sk.push_back(soo - soi * sii.inverse() * soi.transpose());
    }
    const double mx = *std::max_element(logw.begin(), logw.end());
    double z = 0.0;
    for (double& l : logw)
      z += std::exp(l - mx);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
    for (int k = 0; k < 4; ++k) {
      const double h = std::exp(logw[static_cast<std::size_t>(k)] - mx) / z;
      mean += h * mk[static_cast<std::size_t>(k)];
      second += h * (sk[static_cast<std::size_t>(k)] +
                     mk[static_cast<std::size_t>(k)] * mk[static_cast<std::size_t>(k)].transpose());
    }
    const Eigen::Matrix2d cov = second - mean * mean.transpose();
    EXPECT_LT((p.mean - mean).cwiseAbs().maxCoeff(), 1e-9) << x.transpose();
    EXPECT_LT((p.covariance - cov).cwiseAbs().maxCoeff(), 1e-8) << x.transpose();
    EXPECT_TRUE(p.mean.allFinite());
  }
}

TEST(Gmr, FixedAndDynamicAgreeAndQueriesDoNotAllocate) {
  const Gmm g = randomGmm(8, 4, 3);
  const auto fixed = makeGmr<2, 2>(g, {0, 1});
  const auto dyn = makeGmr<>(g, {0, 1});
  GmrWorkspace<2, 2> wf(fixed);
  GmrWorkspace<> wd(dyn);
  Eigen::Vector2d mf;
  Eigen::Matrix2d cf;
  Eigen::VectorXd md(2);
  Eigen::MatrixXd cd(2, 2);
  const Eigen::Vector2d x(0.3, -0.2);
  const Eigen::VectorXd xd = x;
  const long before = g_allocations.load();
  const long eigen_before = g_eigen_violations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 100; ++i) {
    gmr(fixed, wf, x, mf, &cf);
    gmr(dyn, wd, xd, md, &cd);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_EQ(g_eigen_violations.load(), eigen_before);
  EXPECT_LT((mf - md).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((cf - cd).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(wf.h.sum(), 1.0, 1e-12);
}

TEST(Gmr, RejectsBadDimensions) {
  const Gmm g = randomGmm(2, 3, 4);
  EXPECT_THROW(makeGmr<>(g, {0, 0}), std::invalid_argument);
  EXPECT_THROW(makeGmr<>(g, {3}), std::invalid_argument);
  EXPECT_THROW(makeGmr<>(g, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW((makeGmr<2, 2>(g, {0})), std::invalid_argument);
  EXPECT_THROW(makeGmr<>(g, {0}, {0}), std::invalid_argument);
  EXPECT_THROW(gmr(g, {0}, Eigen::Vector2d(1, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
