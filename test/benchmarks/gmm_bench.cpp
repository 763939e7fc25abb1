// GMM / GMR benchmarks: one GMR query (K = 8, 2-D in, 2-D out, mean and covariance) and one EM
// fit of 8 demonstrations x 500 samples, 4-D, K = 8. Median and max over repetitions.
//   gmm_bench --write-data=FILE.csv   also writes the fit's data set (columns s,psi,dl,dtheta)
//                                     for tools/compare_sklearn.py, then runs the benchmarks.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <random>

#include "controllers/gmm.hpp"
#include "controllers/gmr.hpp"
#include "test/controllers/synthetic_demos.hpp"

namespace {

using namespace armscye;

// 8 demonstrations at the paper's elbow angles (Fig. 12), 500 samples each, in dressing
// coordinates (s, psi, delta_l, delta_theta), with 1 mm / 5 mrad recording noise.
Eigen::MatrixXd fitData() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise;
  Eigen::MatrixXd all(8 * 500, 4);
  int row = 0;
  for (double deg : {80.48, 81.65, 87.49, 106.07, 131.13, 143.47, 149.3, 160.98}) {
    const Eigen::MatrixXd s =
        dressingCoordinateSamples(testing::syntheticDemo(deg * M_PI / 180.0, 500), {});
    for (Eigen::Index i = 0; i < s.rows(); ++i, ++row) {
      all.row(row) << s(i, 0), s(i, 1), s(i, 2) + 1e-3 * noise(rng), s(i, 3) + 5e-3 * noise(rng);
    }
  }
  return all;
}

double maxStat(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

void BM_GmrQuery_K8_2in_2out(benchmark::State& state) {
  GmmFitConfig c;
  c.k = 8;
  c.split_merge_candidates = 0;  // the model this query was always timed on
  const Gmm g = fitGmm(fitData(), c).model;
  const auto model = makeGmr<2, 2>(g, {0, 1}, {2, 3});
  GmrWorkspace<2, 2> ws(model);
  Eigen::Vector2d mean;
  Eigen::Matrix2d cov;
  Eigen::Vector2d x(0.3, 2.0);
  for (auto _ : state) {
    x(0) = x(0) > 1.0 ? 0.0 : x(0) + 1e-3;  // move the query so nothing is hoisted
    gmr(model, ws, x, mean, &cov);
    benchmark::DoNotOptimize(mean);
    benchmark::DoNotOptimize(cov);
  }
}
BENCHMARK(BM_GmrQuery_K8_2in_2out)->Repetitions(10)->ComputeStatistics("max", maxStat);

// range(0): k-means++ restarts per initialisation (10 = scikit-learn's KMeans default);
// range(1): 1 = whole fit, 0 = initialisation only (k-means and the first M-step, max_iter 0);
// range(2): split-and-merge candidates per round (0 = plain EM); range(3): n_init.
// {1, 1, 0, 1} is plain EM from one k-means++ start; {1, 1, 5, 5} is the library default with
// n_init 5, the fit tools/compare_sklearn.py compares with scikit-learn (best of 5 inits).
void BM_GmmFit_8x500_4D_K8(benchmark::State& state) {
  const Eigen::MatrixXd x = fitData();
  GmmFitConfig c;
  c.k = 8;
  c.kmeans_n_init = static_cast<int>(state.range(0));
  if (state.range(1) == 0)
    c.max_iter = 0;
  c.split_merge_candidates = static_cast<int>(state.range(2));
  c.n_init = static_cast<int>(state.range(3));
  int iterations = 0;
  double mean_ll = 0.0;
  for (auto _ : state) {
    const GmmFitResult r = fitGmm(x, c);
    iterations = r.iterations;
    mean_ll = r.log_likelihood / static_cast<double>(x.rows());
    benchmark::DoNotOptimize(r.log_likelihood);
  }
  state.counters["em_iterations"] = iterations;
  state.counters["mean_ll"] = mean_ll;
}
BENCHMARK(BM_GmmFit_8x500_4D_K8)
    ->ArgNames({"kmeans_n_init", "em", "split_merge", "n_init"})
    ->Args({1, 1, 0, 1})
    ->Args({1, 0, 0, 1})
    ->Args({10, 1, 0, 1})
    ->Args({1, 1, 5, 1})
    ->Args({1, 1, 5, 5})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("max", maxStat);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    constexpr const char* kFlag = "--write-data=";
    if (std::strncmp(argv[i], kFlag, std::strlen(kFlag)) == 0) {
      const Eigen::MatrixXd x = fitData();
      std::ofstream out(argv[i] + std::strlen(kFlag));
      out.precision(17);
      out << "s,psi,dl,dtheta\n";
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        out << x(r, 0) << ',' << x(r, 1) << ',' << x(r, 2) << ',' << x(r, 3) << '\n';
      }
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
