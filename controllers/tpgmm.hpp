// Task-parameterized GMM (Calinon 2016, "A tutorial on task-parameterized movement learning and
// retrieval"). Each demonstration m comes with P task frames (A_j, b_j) that map frame-local
// coordinates to the world, x = A_j xi + b_j. The data of every demonstration are expressed in
// each of its frames, xi_j = A_j^-1 (x - b_j), stacked into N x (P D) and fitted by EM with a
// block-diagonal covariance: one D x D block per frame, so the likelihood of a sample is the
// product over frames of N(xi_j | mu_k^(j), Sigma_k^(j)). Reproduction for new frames maps each
// component's per-frame Gaussian to the world (A_j mu + b_j, A_j Sigma A_j^T) and fuses the P
// Gaussians with a product of Gaussians; GMR on the time/progress input then gives the path.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "controllers/gmm.hpp"

namespace armscye {

/// One task frame: x_world = A xi_local + b. A must be invertible (usually a rotation,
/// with 1 on the time/progress dimensions and b = 0 there).
struct TaskFrame {
  Eigen::MatrixXd A;  ///< D x D
  Eigen::VectorXd b;  ///< D
};

/// P frame-local GMMs sharing their weights (frames[j].weights are all equal).
struct TpGmm {
  std::vector<Gmm> frames;

  int numFrames() const { return static_cast<int>(frames.size()); }
  int numComponents() const { return frames.empty() ? 0 : frames[0].numComponents(); }
  int dimension() const { return frames.empty() ? 0 : frames[0].dimension(); }
};

/// Throws std::invalid_argument unless every frame model is valid with the same K, D and weights.
void validateTpGmm(const TpGmm& model);

/// One demonstration: world data (N x D, rows = samples) and its P frames (static per demo).
struct TpDemonstration {
  Eigen::MatrixXd data;
  std::vector<TaskFrame> frames;
};

struct TpGmmFitResult {
  TpGmm model;
  GmmFitResult fit;  ///< the EM on the frame-stacked data (its model is the stacked one)
};

/// data (N x D) expressed in a frame: rows xi = A^-1 (x - b).
Eigen::MatrixXd toFrame(const TaskFrame& frame, const Eigen::MatrixXd& data);

/// Frame-stacked data of all demonstrations, N_total x (P D). Throws std::invalid_argument on
/// inconsistent sizes or a singular A.
Eigen::MatrixXd stackFrames(const std::vector<TpDemonstration>& demos);

/// EM with the per-frame block likelihood. `time_column` >= 0: Calinon's time-based
/// initialisation, K equal bins of that column (the time/progress input), instead of k-means++
/// on the stacked data, which would cluster by demonstration rather than by phase.
TpGmmFitResult fitTpGmm(const std::vector<TpDemonstration>& demos, const GmmFitConfig& config,
                        int time_column = 0);

/// Free parameters: K - 1 + P K (D + D (D + 1) / 2).
int tpGmmParameterCount(int k, int p, int d);

struct TpGmmBicSelection {
  std::vector<int> k;
  std::vector<double> bic;
  std::vector<double> log_likelihood;  ///< total, of the stacked data [nats]
  int best_index = 0;
  TpGmmFitResult best;
  int k_max_requested = 0;     ///< the k_max asked for
  bool widened = false;        ///< BIC still fell at k_max: the search went past it
  bool at_upper_edge = false;  ///< the chosen K is the largest tried: not a BIC minimum
};

/// Fits K = k_min..k_max and keeps the lowest BIC; past k_max up to `k_limit` while BIC still
/// falls at the edge, as selectByBic.
TpGmmBicSelection selectTpGmmByBic(const std::vector<TpDemonstration>& demos, int k_min, int k_max,
                                   const GmmFitConfig& config, int time_column = 0,
                                   int k_limit = 0);

/// World GMM for new frames: per component the product over frames of N(A_j mu + b_j,
/// A_j Sigma A_j^T); the weights are kept.
Gmm reproduceTpGmm(const TpGmm& model, const std::vector<TaskFrame>& frames);

}  // namespace armscye
