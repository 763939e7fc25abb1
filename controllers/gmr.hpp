// Gaussian mixture regression: condition a GMM on a subset of its dimensions
// (controllers/README.md §6). For input dims I and output dims O of component k
//   h_k(x)   ∝ w_k N(x | mu_k^I, Sigma_k^II)
//   mu_k(x)  = mu_k^O + Sigma_k^OI (Sigma_k^II)^-1 (x - mu_k^I)
//   Sigma_k^O|I = Sigma_k^OO - Sigma_k^OI (Sigma_k^II)^-1 Sigma_k^IO
//   mean = sum h_k mu_k(x),  cov = sum h_k (Sigma_k^O|I + (mu_k(x) - mean)(mu_k(x) - mean)^T)
// Everything that does not depend on x is precomputed by makeGmr, so gmr() allocates nothing.
// Sizes may be fixed at compile time (GmrModel<2, 1>) for the 1 kHz loop, or dynamic (GmrModel<>).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/gmm.hpp"

namespace armscye {

/// Precomputed conditioning of one GMM on fixed input dimensions (the const model).
template <int DI = Eigen::Dynamic, int DO = Eigen::Dynamic>
struct GmrModel {
  using InputVector = Eigen::Matrix<double, DI, 1>;
  using OutputVector = Eigen::Matrix<double, DO, 1>;
  using InputMatrix = Eigen::Matrix<double, DI, DI>;
  using GainMatrix = Eigen::Matrix<double, DO, DI>;
  using OutputMatrix = Eigen::Matrix<double, DO, DO>;

  std::vector<int> input_dims;         ///< GMM dimensions conditioned on
  std::vector<int> output_dims;        ///< GMM dimensions predicted, in output order
  std::vector<double> log_norm;        ///< log w_k - (|I| ln 2pi + ln det Sigma_k^II) / 2
  std::vector<InputVector> mu_in;      ///< mu_k^I
  std::vector<OutputVector> mu_out;    ///< mu_k^O
  std::vector<InputMatrix> precision;  ///< (Sigma_k^II)^-1
  std::vector<GainMatrix> gain;        ///< Sigma_k^OI (Sigma_k^II)^-1
  std::vector<OutputMatrix> cov_cond;  ///< Sigma_k^O|I

  int numComponents() const { return static_cast<int>(log_norm.size()); }
  int inputDim() const { return static_cast<int>(input_dims.size()); }
  int outputDim() const { return static_cast<int>(output_dims.size()); }
};

/// Per-query scratch, sized once from the model (the mutable data).
template <int DI = Eigen::Dynamic, int DO = Eigen::Dynamic>
struct GmrWorkspace {
  Eigen::VectorXd h;  ///< responsibilities h_k of the last query
  std::vector<typename GmrModel<DI, DO>::OutputVector> mu;  ///< mu_k(x) of the last query
  typename GmrModel<DI, DO>::InputVector diff;
  typename GmrModel<DI, DO>::InputVector scaled;
  typename GmrModel<DI, DO>::OutputVector centred;

  GmrWorkspace()
      : diff(GmrModel<DI, DO>::InputVector::Zero(DI == Eigen::Dynamic ? 0 : DI)),
        scaled(diff),
        centred(GmrModel<DI, DO>::OutputVector::Zero(DO == Eigen::Dynamic ? 0 : DO)) {}
  explicit GmrWorkspace(const GmrModel<DI, DO>& model)
      : h(model.numComponents()),
        mu(static_cast<std::size_t>(model.numComponents()),
           GmrModel<DI, DO>::OutputVector::Zero(model.outputDim())),
        diff(GmrModel<DI, DO>::InputVector::Zero(model.inputDim())),
        scaled(GmrModel<DI, DO>::InputVector::Zero(model.inputDim())),
        centred(GmrModel<DI, DO>::OutputVector::Zero(model.outputDim())) {}
};

/// Precomputes GMR of `gmm` on `input_dims`; `output_dims` empty means all other dimensions in
/// ascending order. Throws std::invalid_argument on an invalid GMM, an out-of-range, repeated or
/// overlapping dimension, or sizes that disagree with fixed DI / DO.
template <int DI = Eigen::Dynamic, int DO = Eigen::Dynamic>
GmrModel<DI, DO> makeGmr(const Gmm& gmm, const std::vector<int>& input_dims,
                         std::vector<int> output_dims = {}) {
  validateGmm(gmm);
  const int d = gmm.dimension();
  std::vector<int> role(static_cast<std::size_t>(d), 0);
  for (int i : input_dims) {
    if (i < 0 || i >= d || role[static_cast<std::size_t>(i)] != 0) {
      throw std::invalid_argument("GMR: input dimension " + std::to_string(i) +
                                  " out of range or repeated (GMM dimension " + std::to_string(d) +
                                  ")");
    }
    role[static_cast<std::size_t>(i)] = 1;
  }
  if (output_dims.empty()) {
    for (int i = 0; i < d; ++i) {
      if (role[static_cast<std::size_t>(i)] == 0)
        output_dims.push_back(i);
    }
  }
  for (int o : output_dims) {
    if (o < 0 || o >= d || role[static_cast<std::size_t>(o)] != 0) {
      throw std::invalid_argument("GMR: output dimension " + std::to_string(o) +
                                  " out of range, repeated or also an input");
    }
    role[static_cast<std::size_t>(o)] = 2;
  }
  const int ni = static_cast<int>(input_dims.size());
  const int no = static_cast<int>(output_dims.size());
  if (ni < 1 || no < 1)
    throw std::invalid_argument("GMR: need at least one input and one output");
  if ((DI != Eigen::Dynamic && DI != ni) || (DO != Eigen::Dynamic && DO != no)) {
    throw std::invalid_argument("GMR: " + std::to_string(ni) + " inputs and " + std::to_string(no) +
                                " outputs do not match the fixed sizes");
  }
  GmrModel<DI, DO> m;
  m.input_dims = input_dims;
  m.output_dims = output_dims;
  const auto ii = Eigen::Map<const Eigen::VectorXi>(input_dims.data(), ni);
  const auto oo = Eigen::Map<const Eigen::VectorXi>(output_dims.data(), no);
  const double log2pi = std::log(2.0 * 3.14159265358979323846);
  for (int k = 0; k < gmm.numComponents(); ++k) {
    const Eigen::MatrixXd& s = gmm.covariances[static_cast<std::size_t>(k)];
    const Eigen::MatrixXd s_ii = s(ii, ii);
    const Eigen::MatrixXd s_oi = s(oo, ii);
    const Eigen::LLT<Eigen::MatrixXd> llt(s_ii);
    const Eigen::MatrixXd prec = llt.solve(Eigen::MatrixXd::Identity(ni, ni));
    const Eigen::MatrixXd gain = s_oi * prec;
    const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    const double w = gmm.weights(k);
    m.log_norm.push_back((w > 0.0 ? std::log(w) : -INFINITY) - 0.5 * (ni * log2pi + log_det));
    m.mu_in.push_back(gmm.means.row(k)(ii).transpose());
    m.mu_out.push_back(gmm.means.row(k)(oo).transpose());
    m.precision.push_back(0.5 * (prec + prec.transpose()));
    m.gain.push_back(gain);
    const Eigen::MatrixXd cc = s(oo, oo) - gain * s_oi.transpose();
    m.cov_cond.push_back(0.5 * (cc + cc.transpose()));
  }
  return m;
}

/// One GMR query: conditional mean, and the mixture covariance when `cov` is not null. Sizes
/// must match the model (a dynamic `cov` is resized only if it has the wrong size). Allocation
/// and exception free; a non-finite input gives a non-finite output.
template <int DI, int DO>
void gmr(const GmrModel<DI, DO>& model, GmrWorkspace<DI, DO>& ws,
         const Eigen::Ref<const typename GmrModel<DI, DO>::InputVector>& x,
         Eigen::Ref<typename GmrModel<DI, DO>::OutputVector> mean,
         typename GmrModel<DI, DO>::OutputMatrix* cov = nullptr) {
  const int k_count = model.numComponents();
  // Log responsibilities and component means.
  double mx = -INFINITY;
  for (int k = 0; k < k_count; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    ws.diff.noalias() = x - model.mu_in[uk];
    ws.scaled.noalias() = model.precision[uk] * ws.diff;
    const double lh = model.log_norm[uk] - 0.5 * ws.diff.dot(ws.scaled);
    ws.h(k) = lh;
    mx = lh > mx ? lh : mx;
    ws.mu[uk] = model.mu_out[uk];
    ws.mu[uk].noalias() += model.gain[uk] * ws.diff;
  }
  // Normalise with log-sum-exp, so a far query keeps finite weights.
  double sum = 0.0;
  for (int k = 0; k < k_count; ++k) {
    ws.h(k) = std::exp(ws.h(k) - mx);
    sum += ws.h(k);
  }
  ws.h /= sum;
  mean.setZero();
  for (int k = 0; k < k_count; ++k)
    mean.noalias() += ws.h(k) * ws.mu[static_cast<std::size_t>(k)];
  if (cov == nullptr)
    return;
  if (cov->rows() != model.outputDim() || cov->cols() != model.outputDim()) {
    cov->resize(model.outputDim(), model.outputDim());
  }
  cov->setZero();
  for (int k = 0; k < k_count; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    ws.centred.noalias() = ws.mu[uk] - mean;
    cov->noalias() += ws.h(k) * model.cov_cond[uk];
    cov->noalias() += ws.h(k) * ws.centred * ws.centred.transpose();
  }
}

/// Conditional mean and covariance of a GMR query.
struct GmrPrediction {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
};

/// Convenience query for tools and tests (allocates; not for the control loop).
GmrPrediction gmr(const Gmm& gmm, const std::vector<int>& input_dims, const Eigen::VectorXd& x);

}  // namespace armscye
