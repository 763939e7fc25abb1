#include "controllers/tpgmm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace armscye {
namespace {

void checkFrames(const std::vector<TaskFrame>& frames, int d, const std::string& where) {
  for (std::size_t j = 0; j < frames.size(); ++j) {
    const TaskFrame& f = frames[j];
    if (f.A.rows() != d || f.A.cols() != d || f.b.size() != d) {
      throw std::invalid_argument(where + ": frame " + std::to_string(j) + " is not of dimension " +
                                  std::to_string(d));
    }
    if (!f.A.allFinite() || !f.b.allFinite()) {
      throw std::invalid_argument(where + ": frame " + std::to_string(j) + " is not finite");
    }
  }
}

}  // namespace

void validateTpGmm(const TpGmm& model) {
  if (model.frames.empty())
    throw std::invalid_argument("TP-GMM: no frames");
  for (std::size_t j = 0; j < model.frames.size(); ++j) {
    const Gmm& g = model.frames[j];
    try {
      validateGmm(g);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("TP-GMM frame " + std::to_string(j) + ": " + e.what());
    }
    if (g.numComponents() != model.numComponents() || g.dimension() != model.dimension()) {
      throw std::invalid_argument("TP-GMM frame " + std::to_string(j) +
                                  ": K or D differs from frame 0");
    }
    if ((g.weights - model.frames[0].weights).cwiseAbs().maxCoeff() > 1e-9) {
      throw std::invalid_argument("TP-GMM frame " + std::to_string(j) +
                                  ": weights differ from frame 0");
    }
  }
}

Eigen::MatrixXd toFrame(const TaskFrame& frame, const Eigen::MatrixXd& data) {
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(frame.A);
  if (!lu.isInvertible())
    throw std::invalid_argument("TP-GMM: frame matrix A is singular");
  return lu.solve((data.rowwise() - frame.b.transpose()).transpose()).transpose();
}

Eigen::MatrixXd stackFrames(const std::vector<TpDemonstration>& demos) {
  if (demos.empty())
    throw std::invalid_argument("TP-GMM: no demonstrations");
  const auto p = static_cast<int>(demos[0].frames.size());
  const auto d = static_cast<int>(demos[0].data.cols());
  if (p < 1 || d < 1)
    throw std::invalid_argument("TP-GMM: need at least one frame and column");
  Eigen::Index n = 0;
  for (std::size_t m = 0; m < demos.size(); ++m) {
    const std::string where = "TP-GMM demonstration " + std::to_string(m);
    if (static_cast<int>(demos[m].frames.size()) != p || demos[m].data.cols() != d) {
      throw std::invalid_argument(where + ": frame count or dimension differs from the first");
    }
    checkFrames(demos[m].frames, d, where);
    n += demos[m].data.rows();
  }
  Eigen::MatrixXd stacked(n, p * d);
  Eigen::Index row = 0;
  for (const TpDemonstration& demo : demos) {
    for (int j = 0; j < p; ++j) {
      stacked.block(row, Eigen::Index{j} * d, demo.data.rows(), d) =
          toFrame(demo.frames[static_cast<std::size_t>(j)], demo.data);
    }
    row += demo.data.rows();
  }
  return stacked;
}

TpGmmFitResult fitTpGmm(const std::vector<TpDemonstration>& demos, const GmmFitConfig& config,
                        int time_column) {
  const Eigen::MatrixXd stacked = stackFrames(demos);
  const auto p = static_cast<int>(demos[0].frames.size());
  const auto d = static_cast<int>(demos[0].data.cols());
  TpGmmFitResult r;
  r.fit = detail::fitBlockGmm(stacked, std::vector<int>(static_cast<std::size_t>(p), d), config,
                              time_column);
  // Split the block-diagonal stacked model into one GMM per frame.
  const Gmm& g = r.fit.model;
  for (int j = 0; j < p; ++j) {
    Gmm f;
    f.weights = g.weights;
    f.means = g.means.middleCols(Eigen::Index{j} * d, d);
    for (const Eigen::MatrixXd& c : g.covariances)
      f.covariances.push_back(c.block(Eigen::Index{j} * d, Eigen::Index{j} * d, d, d));
    r.model.frames.push_back(std::move(f));
  }
  return r;
}

int tpGmmParameterCount(int k, int p, int d) {
  return k - 1 + p * k * (d + d * (d + 1) / 2);
}

TpGmmBicSelection selectTpGmmByBic(const std::vector<TpDemonstration>& demos, int k_min, int k_max,
                                   const GmmFitConfig& config, int time_column, int k_limit) {
  if (k_min < 1 || k_max < k_min) {
    throw std::invalid_argument("TP-GMM BIC selection: need 1 <= k_min <= k_max");
  }
  int n = 0;
  for (const TpDemonstration& demo : demos)
    n += static_cast<int>(demo.data.rows());
  TpGmmBicSelection sel;
  sel.k_max_requested = k_max;
  double best = std::numeric_limits<double>::infinity();
  for (int k = k_min; k <= k_max || (k <= k_limit && bicAtUpperEdge(sel.k.size(), sel.best_index));
       ++k) {
    sel.widened = sel.widened || k > k_max;
    GmmFitConfig c = config;
    c.k = k;
    TpGmmFitResult fit = fitTpGmm(demos, c, time_column);
    const double b =
        bic(fit.fit.log_likelihood,
            tpGmmParameterCount(fit.fit.k_used, fit.model.numFrames(), fit.model.dimension()), n);
    sel.k.push_back(k);
    sel.bic.push_back(b);
    sel.log_likelihood.push_back(fit.fit.log_likelihood);
    if (b < best) {
      best = b;
      sel.best_index = static_cast<int>(sel.k.size()) - 1;
      sel.best = std::move(fit);
    }
  }
  sel.at_upper_edge = bicAtUpperEdge(sel.k.size(), sel.best_index);
  return sel;
}

Gmm reproduceTpGmm(const TpGmm& model, const std::vector<TaskFrame>& frames) {
  validateTpGmm(model);
  const int d = model.dimension();
  if (static_cast<int>(frames.size()) != model.numFrames()) {
    throw std::invalid_argument("TP-GMM: " + std::to_string(frames.size()) +
                                " frames given, model has " + std::to_string(model.numFrames()));
  }
  checkFrames(frames, d, "TP-GMM reproduction");
  Gmm out;
  out.weights = model.frames[0].weights;
  out.means.resize(model.numComponents(), d);
  for (int k = 0; k < model.numComponents(); ++k) {
    // Product of Gaussians: Sigma = (sum Lambda_j)^-1, mu = Sigma sum Lambda_j mu_j.
    Eigen::MatrixXd lambda = Eigen::MatrixXd::Zero(d, d);
    Eigen::VectorXd eta = Eigen::VectorXd::Zero(d);
    for (std::size_t j = 0; j < frames.size(); ++j) {
      const Gmm& g = model.frames[j];
      const Eigen::MatrixXd s =
          frames[j].A * g.covariances[static_cast<std::size_t>(k)] * frames[j].A.transpose();
      const Eigen::VectorXd mu = frames[j].A * g.means.row(k).transpose() + frames[j].b;
      const Eigen::MatrixXd l = s.llt().solve(Eigen::MatrixXd::Identity(d, d));
      lambda += l;
      eta += l * mu;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(lambda);
    Eigen::MatrixXd sigma = llt.solve(Eigen::MatrixXd::Identity(d, d));
    out.means.row(k) = llt.solve(eta).transpose();
    out.covariances.push_back(0.5 * (sigma + sigma.transpose()));
  }
  return out;
}

}  // namespace armscye
