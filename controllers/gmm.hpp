// Gaussian mixture models: k-means++ seeded EM, then split-and-merge moves, with a diagonal
// regulariser, log-sum-exp likelihoods, and model selection by BIC (controllers/README.md §6).
//
// Data are N x D matrices, one sample per row. Log-likelihoods are natural logs [nats].
// Degenerate data never give NaN: fewer distinct points than K reduces K to the number of
// distinct points, a component that loses all its responsibility is re-seeded at the worst
// explained sample, and every such event is counted and described in GmmFitResult.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace armscye {

/// A mixture of K full-covariance Gaussians in D dimensions.
struct Gmm {
  Eigen::VectorXd weights;                   ///< K mixing weights, >= 0, sum 1
  Eigen::MatrixXd means;                     ///< K x D, row k is the mean of component k
  std::vector<Eigen::MatrixXd> covariances;  ///< K symmetric positive-definite D x D matrices

  int numComponents() const { return static_cast<int>(weights.size()); }
  int dimension() const { return static_cast<int>(means.cols()); }
};

/// Throws std::invalid_argument naming the problem (shape, weight sum, non-finite value, a
/// covariance that is not symmetric positive definite) and the component.
void validateGmm(const Gmm& gmm);

struct GmmFitConfig {
  int k = 3;                ///< number of components K
  int max_iter = 100;       ///< EM iterations per initialisation (scikit-learn default)
  double tol = 1e-3;        ///< stop when the mean log-likelihood changes less [nats/sample]
                            ///< (as scikit-learn: its default, on the same quantity)
  double reg_covar = 1e-6;  ///< added to every covariance diagonal [data units^2]
  /// Optional extra per-column regulariser (empty or D entries) [data units^2]: a floor on the
  /// spread along a column sampled at a few values only (the elbow angle of a few postures).
  std::vector<double> reg_covar_dims;
  std::uint64_t seed = 0;  ///< k-means++ seed; same seed, same data -> identical model
  int n_init = 1;          ///< initialisations; the best final log-likelihood wins
  int kmeans_iter = 100;   ///< Lloyd iterations after k-means++ seeding (at most)
  /// k-means++ restarts per initialisation; the lowest inertia seeds EM. 10 is scikit-learn
  /// 1.2's KMeans default; 1 is the default here: on the 8 x 500 dressing benchmark data 10
  /// doubles the fit time and ends in a slightly worse optimum (plain EM, n_init 5: 9.334 vs 9.363
  /// nats/sample).
  int kmeans_n_init = 1;
  /// Split-and-merge EM (Ueda et al. 2000) after each initialisation's EM converges: per round
  /// up to this many moves (merge the two most overlapping components, split the one that
  /// fits its samples worst, EM again) are tried; the first that raises the log-likelihood is
  /// kept. 0 = plain EM. Why: plain EM ends in an optimum that depends on the k-means++
  /// seed; split-and-merge makes the fit nearly seed-independent at a few times the cost
  /// (gmm_bench; figures in the README). Not applied with TP-GMM's time-binned initialisation.
  int split_merge_candidates = 5;
  int split_merge_rounds = 10;  ///< at most this many accepted moves per initialisation
};

struct GmmFitResult {
  Gmm model;
  /// Mean LL per sample at each E-step of the best init's last EM run (after its last accepted
  /// split-and-merge move, if any): non-decreasing.
  std::vector<double> log_likelihood_history;
  double log_likelihood = 0.0;  ///< total LL of `model` on the data [nats]
  bool converged = false;       ///< tol reached before max_iter (best init)
  int iterations = 0;           ///< EM iterations of that last run
  int k_requested = 0;
  int k_used = 0;                   ///< < k_requested when there were fewer distinct points
  int duplicate_points = 0;         ///< samples equal to an earlier sample
  int reseeded_components = 0;      ///< empty components re-seeded, all inits together
  int split_merge_moves = 0;        ///< accepted split-and-merge moves, all inits together
  std::vector<std::string> events;  ///< one sentence per degenerate event
};

/// Fits a GMM by EM. Throws std::invalid_argument on empty or non-finite data or a bad config.
GmmFitResult fitGmm(const Eigen::MatrixXd& data, const GmmFitConfig& config = {});

/// log p(x_n) for each row of `data` (N). The model must be valid.
Eigen::VectorXd logDensity(const Gmm& gmm, const Eigen::MatrixXd& data);

/// Sum of logDensity [nats].
double logLikelihood(const Gmm& gmm, const Eigen::MatrixXd& data);

/// Free parameters of a full-covariance GMM: K D(D+1)/2 + K D + K - 1.
int gmmParameterCount(int k, int d);

/// BIC = -2 LL + p ln N.
double bic(double log_likelihood, int parameter_count, int n);

struct BicSelection {
  std::vector<int> k;                  ///< K tried, ascending
  std::vector<double> bic;             ///< BIC of each (of the K actually used)
  std::vector<double> log_likelihood;  ///< total LL of each [nats]
  int best_index = 0;                  ///< index of the lowest BIC
  GmmFitResult best;                   ///< the chosen fit
  int k_max_requested = 0;             ///< the k_max asked for
  /// BIC was still falling at k_max, so the search went on past it (up to k_limit).
  bool widened = false;
  /// The chosen K is the largest tried (of more than one): BIC was still falling there, so the
  /// choice is the edge of the search, not a minimum of BIC, and should not be trusted.
  bool at_upper_edge = false;
};

/// True when the lowest BIC is the last of more than one K tried (BIC still falling there).
inline bool bicAtUpperEdge(std::size_t k_count, int best_index) {
  return k_count > 1 && best_index == static_cast<int>(k_count) - 1;
}

/// Fits K = k_min..k_max (config.k ignored) and keeps the lowest BIC. When the lowest BIC sits
/// on the upper edge (K = k_max, BIC still falling) and `k_limit` > k_max, the search goes on one
/// K at a time until BIC rises or K reaches k_limit (`widened`); `at_upper_edge` says the
/// final choice is still on the edge.
BicSelection selectByBic(const Eigen::MatrixXd& data, int k_min, int k_max,
                         const GmmFitConfig& config = {}, int k_limit = 0);

namespace detail {
/// EM with block-diagonal covariances: `block_sizes` partitions the D columns into consecutive
/// blocks whose cross-covariances are zero (the likelihood is the product over blocks). One
/// block of size D is the ordinary full-covariance GMM; TP-GMM uses one block per task frame.
/// `init_column` >= 0 replaces k-means++ by K equal bins of that column (one init only).
GmmFitResult fitBlockGmm(const Eigen::MatrixXd& data, const std::vector<int>& block_sizes,
                         const GmmFitConfig& config, int init_column = -1);
}  // namespace detail

}  // namespace armscye
