#include "controllers/gmm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace armscye {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
// A component with less total responsibility than this many samples counts as empty.
constexpr double kEmptyComponent = 1e-3;

// Uniform in [0, 1) from the raw engine: std distributions differ between standard libraries,
// the engine's output does not, so a seed gives the same model everywhere.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

struct Blocks {
  std::vector<int> offset;
  std::vector<int> size;
};

// Mixture parameters in the fit's internal layout: means as columns (D x K).
struct Params {
  Eigen::VectorXd w;
  Eigen::MatrixXd mu;
  std::vector<Eigen::MatrixXd> cov;
  int k() const { return static_cast<int>(w.size()); }
};

struct Counters {
  int reseeded = 0;
  int removed = 0;
  std::vector<std::string>* events = nullptr;
};

// Cholesky factor of a covariance block; if it is numerically indefinite, add growing jitter
// to the diagonal (reported) instead of producing NaN.
Eigen::LLT<Eigen::MatrixXd> robustLlt(const Eigen::MatrixXd& s, double reg, Counters* counters) {
  Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (llt.info() == Eigen::Success) return llt;
  const double scale = std::max(s.diagonal().cwiseAbs().maxCoeff(), 1.0);
  double jitter = std::max(reg, 1e-12 * scale);
  for (int i = 0; i < 20; ++i, jitter *= 10.0) {
    llt.compute(s + jitter * Eigen::MatrixXd::Identity(s.rows(), s.cols()));
    if (llt.info() == Eigen::Success) {
      if (counters != nullptr && counters->events != nullptr) {
        counters->events->push_back("covariance not positive definite: added " +
                                    std::to_string(jitter) + " to its diagonal");
      }
      return llt;
    }
  }
  throw std::runtime_error("GMM fit: covariance could not be made positive definite");
}

// log(w_k) + log N(x_n | mu_k, Sigma_k) for all n into row k of `logp`; `buf` is D x N scratch.
void componentLogProb(const Eigen::MatrixXd& xt, const Blocks& blocks, double log_w,
                      const Eigen::VectorXd& mu, const Eigen::MatrixXd& cov, double reg,
                      Counters* counters, Eigen::MatrixXd& buf,
                      Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) {
  const Eigen::Index d = xt.rows();
  double log_det = 0.0;
  out.setZero();
  for (std::size_t b = 0; b < blocks.size.size(); ++b) {
    const int o = blocks.offset[b];
    const int s = blocks.size[b];
    const Eigen::LLT<Eigen::MatrixXd> llt = robustLlt(cov.block(o, o, s, s), reg, counters);
    auto diff = buf.middleRows(o, s);
    diff = xt.middleRows(o, s).colwise() - mu.segment(o, s);
    llt.matrixL().solveInPlace(diff);
    out -= 0.5 * diff.colwise().squaredNorm();
    log_det += 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  }
  out.array() += log_w - 0.5 * (static_cast<double>(d) * kLog2Pi + log_det);
}

// E-step: responsibilities (K x N) and per-sample log-likelihood; returns the mean LL.
double eStep(const Eigen::MatrixXd& xt, const Blocks& blocks, const Params& p, double reg,
             Counters* counters, Eigen::MatrixXd& buf, Eigen::MatrixXd& resp,
             Eigen::RowVectorXd& ll) {
  const Eigen::Index n = xt.cols();
  resp.resize(p.k(), n);
  for (int k = 0; k < p.k(); ++k) {
    const double log_w = p.w(k) > 0.0 ? std::log(p.w(k)) : -std::numeric_limits<double>::infinity();
    componentLogProb(xt, blocks, log_w, p.mu.col(k), p.cov[k], reg, counters, buf, resp.row(k));
  }
  // Log-sum-exp over components: far samples do not underflow to log(0).
  const Eigen::RowVectorXd mx = resp.colwise().maxCoeff();
  resp.rowwise() -= mx;
  resp = resp.array().exp();
  const Eigen::RowVectorXd sums = resp.colwise().sum();
  ll = mx.array() + sums.array().log();
  resp.array().rowwise() /= sums.array();
  return ll.mean();
}

void zeroOffBlocks(const Blocks& blocks, Eigen::MatrixXd& cov) {
  if (blocks.size.size() == 1) return;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(cov.rows(), cov.cols());
  for (std::size_t b = 0; b < blocks.size.size(); ++b) {
    const int o = blocks.offset[b];
    const int s = blocks.size[b];
    out.block(o, o, s, s) = cov.block(o, o, s, s);
  }
  cov = out;
}

// M-step from responsibilities. Empty components are re-seeded at the worst explained samples;
// past `max_reseeds` they are removed instead, so a fit always terminates.
void mStep(const Eigen::MatrixXd& xt, const Blocks& blocks, const Eigen::MatrixXd& resp,
           const Eigen::RowVectorXd& ll, const Eigen::VectorXd& reg, const Eigen::MatrixXd& global_cov,
           int max_reseeds, Params& p, Counters& counters, Eigen::MatrixXd& buf) {
  const Eigen::Index n = xt.cols();
  const Eigen::Index d = xt.rows();
  const Eigen::VectorXd nk = resp.rowwise().sum();
  std::vector<Eigen::Index> worst;  // samples by ascending log-likelihood, built on demand
  std::size_t next_worst = 0;
  std::vector<int> keep;
  for (int k = 0; k < p.k(); ++k) {
    if (nk(k) >= kEmptyComponent) {
      p.w(k) = nk(k) / static_cast<double>(n);
      p.mu.col(k).noalias() = xt * resp.row(k).transpose() / nk(k);
      buf = xt.colwise() - p.mu.col(k);
      const Eigen::MatrixXd weighted = buf.array().rowwise() * resp.row(k).array();
      p.cov[k].noalias() = weighted * buf.transpose() / nk(k);
      zeroOffBlocks(blocks, p.cov[k]);
      p.cov[k].diagonal() += reg;
      keep.push_back(k);
      continue;
    }
    if (counters.reseeded >= max_reseeds) {
      ++counters.removed;
      if (counters.events != nullptr) {
        counters.events->push_back("component emptied again after " +
                                   std::to_string(max_reseeds) + " re-seeds: removed");
      }
      continue;
    }
    if (worst.empty()) {
      worst.resize(static_cast<std::size_t>(n));
      std::iota(worst.begin(), worst.end(), Eigen::Index{0});
      std::stable_sort(worst.begin(), worst.end(),
                       [&](Eigen::Index a, Eigen::Index b) { return ll(a) < ll(b); });
    }
    const Eigen::Index i = worst[std::min(next_worst++, worst.size() - 1)];
    p.w(k) = 1.0 / static_cast<double>(n);
    p.mu.col(k) = xt.col(i);
    p.cov[k] = global_cov;
    ++counters.reseeded;
    if (counters.events != nullptr) {
      counters.events->push_back("component " + std::to_string(k) +
                                 " emptied: re-seeded at sample " + std::to_string(i));
    }
    keep.push_back(k);
  }
  if (static_cast<int>(keep.size()) < p.k()) {
    Params q;
    q.w.resize(static_cast<Eigen::Index>(keep.size()));
    q.mu.resize(d, static_cast<Eigen::Index>(keep.size()));
    for (std::size_t j = 0; j < keep.size(); ++j) {
      q.w(static_cast<Eigen::Index>(j)) = p.w(keep[j]);
      q.mu.col(static_cast<Eigen::Index>(j)) = p.mu.col(keep[j]);
      q.cov.push_back(p.cov[static_cast<std::size_t>(keep[j])]);
    }
    p = std::move(q);
  }
  p.w /= p.w.sum();
}

// k-means++ seeding followed by Lloyd iterations; returns the labels.
std::vector<int> kmeans(const Eigen::MatrixXd& xt, int k, int iters, std::mt19937_64& rng) {
  const Eigen::Index n = xt.cols();
  Eigen::MatrixXd centers(xt.rows(), k);
  auto pick = [&](double u) {
    return std::min<Eigen::Index>(static_cast<Eigen::Index>(u * static_cast<double>(n)), n - 1);
  };
  centers.col(0) = xt.col(pick(uniform01(rng)));
  Eigen::RowVectorXd d2 = (xt.colwise() - centers.col(0)).colwise().squaredNorm();
  for (int c = 1; c < k; ++c) {
    const double total = d2.sum();
    Eigen::Index chosen = pick(uniform01(rng));
    if (total > 0.0) {
      // Sample proportional to the squared distance to the nearest chosen centre.
      double r = uniform01(rng) * total;
      chosen = n - 1;
      for (Eigen::Index i = 0; i < n; ++i) {
        r -= d2(i);
        if (r < 0.0 && d2(i) > 0.0) {
          chosen = i;
          break;
        }
      }
      while (d2(chosen) <= 0.0 && chosen > 0) --chosen;
    }
    centers.col(c) = xt.col(chosen);
    d2 = d2.cwiseMin((xt.colwise() - centers.col(c)).colwise().squaredNorm());
  }
  std::vector<int> labels(static_cast<std::size_t>(n), -1);
  Eigen::MatrixXd dist(k, n);
  for (int it = 0; it < std::max(iters, 1); ++it) {
    for (int c = 0; c < k; ++c) {
      dist.row(c) = (xt.colwise() - centers.col(c)).colwise().squaredNorm();
    }
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best = 0;
      dist.col(i).minCoeff(&best);
      if (labels[static_cast<std::size_t>(i)] != static_cast<int>(best)) {
        labels[static_cast<std::size_t>(i)] = static_cast<int>(best);
        changed = true;
      }
    }
    if (!changed) break;
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(xt.rows(), k);
    Eigen::VectorXd count = Eigen::VectorXd::Zero(k);
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.col(labels[static_cast<std::size_t>(i)]) += xt.col(i);
      count(labels[static_cast<std::size_t>(i)]) += 1.0;
    }
    for (int c = 0; c < k; ++c) {
      if (count(c) > 0.0) centers.col(c) = sum.col(c) / count(c);  // empty: keep the centre
    }
  }
  return labels;
}

void checkData(const Eigen::MatrixXd& data, const std::vector<int>& block_sizes,
               const GmmFitConfig& config) {
  if (data.rows() < 1 || data.cols() < 1) {
    throw std::invalid_argument("GMM fit: data must have at least one sample and one column");
  }
  if (!data.allFinite()) throw std::invalid_argument("GMM fit: data contain NaN or inf");
  int sum = 0;
  for (int s : block_sizes) {
    if (s < 1) throw std::invalid_argument("GMM fit: block sizes must be positive");
    sum += s;
  }
  if (sum != data.cols()) {
    throw std::invalid_argument("GMM fit: block sizes do not add up to the data dimension");
  }
  if (config.k < 1) throw std::invalid_argument("GMM fit: k must be >= 1");
  if (config.max_iter < 0) throw std::invalid_argument("GMM fit: max_iter must be >= 0");
  if (!(config.tol >= 0.0)) throw std::invalid_argument("GMM fit: tol must be >= 0");
  if (!(config.reg_covar >= 0.0)) throw std::invalid_argument("GMM fit: reg_covar must be >= 0");
  if (config.n_init < 1) throw std::invalid_argument("GMM fit: n_init must be >= 1");
  if (!config.reg_covar_dims.empty()) {
    if (static_cast<Eigen::Index>(config.reg_covar_dims.size()) != data.cols()) {
      throw std::invalid_argument("GMM fit: reg_covar_dims must have one entry per column");
    }
    for (double r : config.reg_covar_dims) {
      if (!(r >= 0.0) || !std::isfinite(r)) {
        throw std::invalid_argument("GMM fit: reg_covar_dims must be finite and >= 0");
      }
    }
  }
}

// Number of distinct rows (exact equality).
int countDistinct(const Eigen::MatrixXd& data) {
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(data.rows()));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  auto less = [&](Eigen::Index a, Eigen::Index b) {
    for (Eigen::Index j = 0; j < data.cols(); ++j) {
      if (data(a, j) != data(b, j)) return data(a, j) < data(b, j);
    }
    return false;
  };
  std::sort(idx.begin(), idx.end(), less);
  int distinct = 1;
  for (std::size_t i = 1; i < idx.size(); ++i) {
    if (less(idx[i - 1], idx[i])) ++distinct;
  }
  return distinct;
}

}  // namespace

void validateGmm(const Gmm& gmm) {
  const int k = gmm.numComponents();
  const int d = gmm.dimension();
  if (k < 1) throw std::invalid_argument("GMM: no components");
  if (d < 1) throw std::invalid_argument("GMM: dimension must be >= 1");
  if (gmm.means.rows() != k) {
    throw std::invalid_argument("GMM: means has " + std::to_string(gmm.means.rows()) +
                                " rows, expected K = " + std::to_string(k));
  }
  if (static_cast<int>(gmm.covariances.size()) != k) {
    throw std::invalid_argument("GMM: " + std::to_string(gmm.covariances.size()) +
                                " covariances, expected K = " + std::to_string(k));
  }
  if (!gmm.weights.allFinite() || (gmm.weights.array() < 0.0).any()) {
    throw std::invalid_argument("GMM: weights must be finite and >= 0");
  }
  if (std::abs(gmm.weights.sum() - 1.0) > 1e-6) {
    throw std::invalid_argument("GMM: weights sum to " + std::to_string(gmm.weights.sum()) +
                                ", expected 1");
  }
  if (!gmm.means.allFinite()) throw std::invalid_argument("GMM: means must be finite");
  for (int i = 0; i < k; ++i) {
    const Eigen::MatrixXd& c = gmm.covariances[static_cast<std::size_t>(i)];
    const std::string which = "GMM: component " + std::to_string(i) + ": covariance ";
    if (c.rows() != d || c.cols() != d) {
      throw std::invalid_argument(which + "is " + std::to_string(c.rows()) + "x" +
                                  std::to_string(c.cols()) + ", expected " + std::to_string(d) +
                                  "x" + std::to_string(d));
    }
    if (!c.allFinite()) throw std::invalid_argument(which + "is not finite");
    const double tol = 1e-9 * std::max(1.0, c.cwiseAbs().maxCoeff());
    if ((c - c.transpose()).cwiseAbs().maxCoeff() > tol) {
      throw std::invalid_argument(which + "is not symmetric");
    }
    Eigen::LLT<Eigen::MatrixXd> llt(c);
    if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().array() > 0.0).all()) {
      throw std::invalid_argument(which + "is not positive definite");
    }
  }
}

Eigen::VectorXd logDensity(const Gmm& gmm, const Eigen::MatrixXd& data) {
  if (data.cols() != gmm.dimension()) {
    throw std::invalid_argument("GMM: data have " + std::to_string(data.cols()) +
                                " columns, model dimension is " +
                                std::to_string(gmm.dimension()));
  }
  const Eigen::MatrixXd xt = data.transpose();
  Params p{gmm.weights, gmm.means.transpose(), gmm.covariances};
  const Blocks blocks{{0}, {gmm.dimension()}};
  Eigen::MatrixXd buf(xt.rows(), xt.cols());
  Eigen::MatrixXd resp;
  Eigen::RowVectorXd ll;
  eStep(xt, blocks, p, 0.0, nullptr, buf, resp, ll);
  return ll.transpose();
}

double logLikelihood(const Gmm& gmm, const Eigen::MatrixXd& data) {
  return logDensity(gmm, data).sum();
}

int gmmParameterCount(int k, int d) { return k * d * (d + 1) / 2 + k * d + k - 1; }

double bic(double log_likelihood, int parameter_count, int n) {
  return -2.0 * log_likelihood + static_cast<double>(parameter_count) * std::log(n);
}

namespace detail {

GmmFitResult fitBlockGmm(const Eigen::MatrixXd& data, const std::vector<int>& block_sizes,
                         const GmmFitConfig& config, int init_column) {
  checkData(data, block_sizes, config);
  if (init_column >= data.cols()) throw std::invalid_argument("GMM fit: init_column out of range");
  GmmFitResult result;
  result.k_requested = config.k;
  const Eigen::Index n = data.rows();
  const Eigen::Index d = data.cols();
  Blocks blocks;
  for (int o = 0; int s : block_sizes) {
    blocks.offset.push_back(o);
    blocks.size.push_back(s);
    o += s;
  }

  // Degenerate data: duplicates are reported, K is reduced to the number of distinct points.
  const int distinct = countDistinct(data);
  result.duplicate_points = static_cast<int>(n) - distinct;
  if (result.duplicate_points > 0) {
    result.events.push_back(std::to_string(result.duplicate_points) + " duplicate samples");
  }
  const int k = std::min(config.k, distinct);
  if (k < config.k) {
    result.events.push_back("only " + std::to_string(distinct) + " distinct samples for K = " +
                            std::to_string(config.k) + ": K reduced to " + std::to_string(k));
  }

  const Eigen::MatrixXd xt = data.transpose();
  const Eigen::VectorXd mean = xt.rowwise().mean();
  const Eigen::MatrixXd centred = xt.colwise() - mean;
  Eigen::MatrixXd global_cov = centred * centred.transpose() / static_cast<double>(n);
  zeroOffBlocks(blocks, global_cov);
  Eigen::VectorXd reg = Eigen::VectorXd::Constant(d, config.reg_covar);
  if (!config.reg_covar_dims.empty()) reg += Eigen::Map<const Eigen::VectorXd>(config.reg_covar_dims.data(), d);
  global_cov.diagonal() += reg;

  Eigen::MatrixXd buf(d, n);
  Eigen::MatrixXd resp;
  Eigen::RowVectorXd ll;
  double best_ll = -std::numeric_limits<double>::infinity();
  // A deterministic initialisation needs only one run.
  const int n_init = init_column >= 0 ? 1 : config.n_init;
  for (int init = 0; init < n_init; ++init) {
    std::mt19937_64 rng(splitMix64(config.seed + static_cast<std::uint64_t>(init)));
    std::vector<std::string> events;
    Counters counters{0, 0, &events};
    const int max_reseeds = 2 * k + 2;

    // Initial parameters: an M-step on the hard k-means assignment.
    std::vector<int> labels;
    if (init_column >= 0) {
      // Equal bins of one column (Calinon's time-based initialisation).
      const double lo = xt.row(init_column).minCoeff();
      const double span = xt.row(init_column).maxCoeff() - lo;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double u = span > 0.0 ? (xt(init_column, i) - lo) / span : 0.0;
        labels.push_back(std::clamp(static_cast<int>(u * k), 0, k - 1));
      }
    } else {
      labels = kmeans(xt, k, config.kmeans_iter, rng);
    }
    resp = Eigen::MatrixXd::Zero(k, n);
    for (Eigen::Index i = 0; i < n; ++i) resp(labels[static_cast<std::size_t>(i)], i) = 1.0;
    ll = Eigen::RowVectorXd::Zero(n);
    Params p{Eigen::VectorXd::Constant(k, 1.0 / k), Eigen::MatrixXd::Zero(d, k),
             std::vector<Eigen::MatrixXd>(static_cast<std::size_t>(k), global_cov)};
    mStep(xt, blocks, resp, ll, reg, global_cov, max_reseeds, p, counters, buf);

    std::vector<double> history;
    bool converged = false;
    int iterations = 0;
    double prev = 0.0;
    for (int it = 0;; ++it) {
      const double mean_ll = eStep(xt, blocks, p, config.reg_covar, &counters, buf, resp, ll);
      history.push_back(mean_ll);
      if (it > 0 && std::abs(mean_ll - prev) < config.tol) {
        converged = true;
        break;
      }
      if (it == config.max_iter) break;
      prev = mean_ll;
      mStep(xt, blocks, resp, ll, reg, global_cov, max_reseeds, p, counters, buf);
      iterations = it + 1;
    }
    result.reseeded_components += counters.reseeded;
    for (auto& e : events) {
      result.events.push_back((n_init > 1 ? "init " + std::to_string(init) + ": " : "") +
                              e);
    }
    const double total = history.back() * static_cast<double>(n);
    if (init == 0 || total > best_ll) {
      best_ll = total;
      result.model.weights = p.w;
      result.model.means = p.mu.transpose();
      result.model.covariances = p.cov;
      result.log_likelihood_history = std::move(history);
      result.converged = converged;
      result.iterations = iterations;
      result.k_used = p.k();
    }
  }
  result.log_likelihood = best_ll;
  return result;
}

}  // namespace detail

GmmFitResult fitGmm(const Eigen::MatrixXd& data, const GmmFitConfig& config) {
  return detail::fitBlockGmm(data, {static_cast<int>(data.cols())}, config, -1);
}

BicSelection selectByBic(const Eigen::MatrixXd& data, int k_min, int k_max,
                         const GmmFitConfig& config) {
  if (k_min < 1 || k_max < k_min) {
    throw std::invalid_argument("BIC selection: need 1 <= k_min <= k_max");
  }
  BicSelection sel;
  double best = std::numeric_limits<double>::infinity();
  for (int k = k_min; k <= k_max; ++k) {
    GmmFitConfig c = config;
    c.k = k;
    GmmFitResult fit = fitGmm(data, c);
    const double b = bic(fit.log_likelihood,
                         gmmParameterCount(fit.k_used, static_cast<int>(data.cols())),
                         static_cast<int>(data.rows()));
    sel.k.push_back(k);
    sel.bic.push_back(b);
    sel.log_likelihood.push_back(fit.log_likelihood);
    if (b < best) {
      best = b;
      sel.best_index = static_cast<int>(sel.k.size()) - 1;
      sel.best = std::move(fit);
    }
  }
  return sel;
}

}  // namespace armscye
