#include "controllers/gmm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <utility>

namespace armscye {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
// A component with less total responsibility than this many samples counts as empty.
constexpr double kEmptyComponent = 1e-3;

// Uniform in [0, 1) from the raw engine: std distributions differ between standard libraries,
// the engine's output does not, so a seed gives the same model everywhere.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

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
  if (llt.info() == Eigen::Success)
    return llt;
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

// Rows per pass of the E- and M-step: a chunk of centred data (kChunk x D) and its
// responsibilities (kChunk x K) stay in L1 cache while every component visits them, instead of
// one pass over all N samples per component and per column.
constexpr Eigen::Index kChunk = 256;
// ln 2^-60: a component whose log-density is this far below the sample's best contributes
// less than the rounding of the sum; its responsibility is set to 0 without an exp.
constexpr double kNegligibleLog = -41.588830833596715;

// Scratch buffers of one fit, sized once: the EM loop allocates nothing per sample.
struct Workspace {
  Eigen::MatrixXd diff;                // chunk x D, centred data
  Eigen::MatrixXd z;                   // chunk x D, weighted centred data (M-step)
  Eigen::VectorXd white;               // chunk, one whitened coordinate (E-step)
  Eigen::VectorXd mx;                  // chunk, log-sum-exp shift
  Eigen::VectorXd sums;                // chunk
  std::vector<Eigen::MatrixXd> l_inv;  // per component: block-diagonal L^-1 (D x D)
  Eigen::MatrixXd l_inv_mu;            // D x K, column k: L_k^-1 mu_k
  std::vector<double> log_norm;        // per component: log w_k - (D ln 2 pi + ln det) / 2
  void resize(Eigen::Index n, Eigen::Index d) {
    const Eigen::Index rows = std::min(n, kChunk);
    diff.resize(rows, d);
    z.resize(rows, d);
    white.resize(rows);
    mx.resize(rows);
    sums.resize(rows);
  }
};

// Per component and block one Cholesky factor L (once per E-step): the inverse factor and the
// normalising constant of log(w_k) + log N(x | mu_k, Sigma_k).
void factorComponents(const Blocks& blocks, const Params& p, Eigen::Index d, double reg,
                      Counters* counters, Workspace& ws) {
  ws.l_inv.resize(static_cast<std::size_t>(p.k()));
  ws.log_norm.resize(static_cast<std::size_t>(p.k()));
  ws.l_inv_mu.resize(d, p.k());
  for (int k = 0; k < p.k(); ++k) {
    Eigen::MatrixXd& l_inv = ws.l_inv[static_cast<std::size_t>(k)];
    l_inv.setZero(d, d);
    double log_det = 0.0;
    for (std::size_t b = 0; b < blocks.size.size(); ++b) {
      const int o = blocks.offset[b];
      const int s = blocks.size[b];
      const Eigen::LLT<Eigen::MatrixXd> llt = robustLlt(p.cov[k].block(o, o, s, s), reg, counters);
      l_inv.block(o, o, s, s) = llt.matrixL().solve(Eigen::MatrixXd::Identity(s, s));
      log_det += 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    }
    ws.l_inv_mu.col(k) = l_inv * p.mu.col(k);
    const double log_w = p.w(k) > 0.0 ? std::log(p.w(k)) : -std::numeric_limits<double>::infinity();
    ws.log_norm[static_cast<std::size_t>(k)] =
        log_w - 0.5 * (static_cast<double>(d) * kLog2Pi + log_det);
  }
}

// E-step: responsibilities (N x K) and per-sample log-likelihood (N); returns the mean LL.
// Per chunk and component the centred block is whitened, z = L^-1 (x - mu), by column axpys
// over contiguous chunk columns (for the small D a general product spends more time packing
// than in its kernel), then the chunk's log-sum-exp over components, so far samples do not
// underflow to log(0).
double eStep(const Eigen::MatrixXd& x, const Blocks& blocks, const Params& p, double reg,
             Counters* counters, Workspace& ws, Eigen::MatrixXd& resp, Eigen::VectorXd& ll) {
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  const int kk = p.k();
  resp.resize(n, kk);
  ll.resize(n);
  factorComponents(blocks, p, d, reg, counters, ws);
  for (Eigen::Index r0 = 0; r0 < n; r0 += kChunk) {
    const Eigen::Index m = std::min(kChunk, n - r0);
    const auto xc = x.middleRows(r0, m);
    auto rc = resp.middleRows(r0, m);
    auto z = ws.white.head(m);
    for (int k = 0; k < kk; ++k) {
      const Eigen::MatrixXd& l_inv = ws.l_inv[static_cast<std::size_t>(k)];
      auto out = rc.col(k);
      out.setConstant(ws.log_norm[static_cast<std::size_t>(k)]);
      for (std::size_t b = 0; b < blocks.size.size(); ++b) {
        const int o = blocks.offset[b];
        for (int j = 0; j < blocks.size[b]; ++j) {
          // z_j = (L^-1 x)_j - (L^-1 mu)_j, as scikit-learn: no centred copy of the chunk.
          z.setConstant(-ws.l_inv_mu(o + j, k));
          for (int i = 0; i <= j; ++i)
            z += l_inv(o + j, o + i) * xc.col(o + i);
          out -= 0.5 * z.cwiseAbs2();
        }
      }
    }
    auto mx = ws.mx.head(m);
    auto sums = ws.sums.head(m);
    mx = rc.col(0);
    for (int k = 1; k < kk; ++k)
      mx = mx.cwiseMax(rc.col(k));
    // Most samples lie far out in all but one or two components: below kNegligibleLog the
    // term is under 2^-60 of the largest, lost in the sum anyway, and skips its exp.
    for (Eigen::Index i = 0; i < m; ++i) {
      double sum = 0.0;
      for (int k = 0; k < kk; ++k) {
        const double v = rc(i, k) - mx(i);
        const double e = v > kNegligibleLog ? std::exp(v) : 0.0;
        rc(i, k) = e;
        sum += e;
      }
      sums(i) = sum;
    }
    ll.segment(r0, m).array() = mx.array() + sums.array().log();
    sums = sums.cwiseInverse();
    for (int k = 0; k < kk; ++k)
      rc.col(k).array() *= sums.array();
  }
  return ll.mean();
}

void zeroOffBlocks(const Blocks& blocks, Eigen::MatrixXd& cov) {
  if (blocks.size.size() == 1)
    return;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(cov.rows(), cov.cols());
  for (std::size_t b = 0; b < blocks.size.size(); ++b) {
    const int o = blocks.offset[b];
    const int s = blocks.size[b];
    out.block(o, o, s, s) = cov.block(o, o, s, s);
  }
  cov = out;
}

// The M-step's weights and means: a component with samples is fitted (its covariance zeroed for
// accumulateCovariances), an empty one re-seeded at the worst explained samples or, past
// `max_reseeds`, removed. Appends the fitted and the kept components to `fitted` and `keep`.
void fitOrReseed(const Eigen::MatrixXd& x, const Eigen::MatrixXd& resp, const Eigen::VectorXd& nk,
                 const Eigen::VectorXd& ll, const Eigen::MatrixXd& global_cov, int max_reseeds,
                 Params& p, Counters& counters, std::vector<int>& fitted, std::vector<int>& keep) {
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  const Eigen::MatrixXd weighted_sums = x.transpose() * resp;  // D x K
  std::vector<Eigen::Index> worst;  // samples by ascending log-likelihood, built on demand
  std::size_t next_worst = 0;
  for (int k = 0; k < p.k(); ++k) {
    if (nk(k) >= kEmptyComponent) {
      p.w(k) = nk(k) / static_cast<double>(n);
      p.mu.col(k) = weighted_sums.col(k) / nk(k);
      p.cov[k].setZero(d, d);
      fitted.push_back(k);
      keep.push_back(k);
      continue;
    }
    if (counters.reseeded >= max_reseeds) {
      ++counters.removed;
      if (counters.events != nullptr) {
        counters.events->push_back("component emptied again after " + std::to_string(max_reseeds) +
                                   " re-seeds: removed");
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
    p.mu.col(k) = x.row(i).transpose();
    p.cov[k] = global_cov;
    ++counters.reseeded;
    if (counters.events != nullptr) {
      counters.events->push_back("component " + std::to_string(k) +
                                 " emptied: re-seeded at sample " + std::to_string(i));
    }
    keep.push_back(k);
  }
}

// Sigma_k = (X - mu)^T diag(r_k) (X - mu) / N_k on centred data, chunk by chunk: dot products
// of contiguous chunk columns, within the diagonal blocks only (cross-block terms are zero).
void accumulateCovariances(const Eigen::MatrixXd& x, const Blocks& blocks,
                           const Eigen::MatrixXd& resp, const Eigen::VectorXd& nk,
                           const Eigen::VectorXd& reg, const std::vector<int>& fitted, Params& p,
                           Workspace& ws) {
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  for (Eigen::Index r0 = 0; r0 < n; r0 += kChunk) {
    const Eigen::Index m = std::min(kChunk, n - r0);
    const auto xc = x.middleRows(r0, m);
    auto diff = ws.diff.topRows(m);
    auto z = ws.z.topRows(m);
    for (int k : fitted) {
      // Components are local: a chunk outside one's support adds exact zeros, skip it.
      if (resp.col(k).segment(r0, m).maxCoeff() <= 0.0)
        continue;
      diff.noalias() = xc.rowwise() - p.mu.col(k).transpose();
      z = diff.array().colwise() * resp.col(k).segment(r0, m).array();
      Eigen::MatrixXd& cov = p.cov[k];
      for (std::size_t b = 0; b < blocks.size.size(); ++b) {
        const int o = blocks.offset[b];
        for (int a = o; a < o + blocks.size[b]; ++a) {
          for (int c = o; c <= a; ++c)
            cov(a, c) += z.col(a).dot(diff.col(c));
        }
      }
    }
  }
  for (int k : fitted) {
    Eigen::MatrixXd& cov = p.cov[k];
    cov /= nk(k);
    for (Eigen::Index a = 0; a < d; ++a) {
      for (Eigen::Index c = a + 1; c < d; ++c)
        cov(a, c) = cov(c, a);
    }
    cov.diagonal() += reg;
  }
}

// M-step from responsibilities (N x K). Empty components are re-seeded at the worst explained
// samples; past `max_reseeds` they are removed instead, so a fit always terminates.
void mStep(const Eigen::MatrixXd& x, const Blocks& blocks, const Eigen::MatrixXd& resp,
           const Eigen::VectorXd& ll, const Eigen::VectorXd& reg, const Eigen::MatrixXd& global_cov,
           int max_reseeds, Params& p, Counters& counters, Workspace& ws) {
  const Eigen::Index d = x.cols();
  const Eigen::VectorXd nk = resp.colwise().sum().transpose();
  std::vector<int> keep;
  std::vector<int> fitted;  // components whose covariance is estimated from their samples
  fitOrReseed(x, resp, nk, ll, global_cov, max_reseeds, p, counters, fitted, keep);
  accumulateCovariances(x, blocks, resp, nk, reg, fitted, p, ws);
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

struct KmeansResult {
  std::vector<int> labels;
  double inertia = 0.0;  // sum of squared distances to the assigned centres
};

// Greedy k-means++ seeding (as scikit-learn): each next centre is, of 2 + ln K candidates
// drawn proportional to the squared distance to the nearest chosen centre, the one that lowers
// the potential most. Returns the centres as columns (D x K).
Eigen::MatrixXd seedCentres(const Eigen::MatrixXd& x, int k, std::mt19937_64& rng) {
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  Eigen::MatrixXd centers(d, k);
  auto pick = [&](double u) {
    return std::min<Eigen::Index>(static_cast<Eigen::Index>(u * static_cast<double>(n)), n - 1);
  };
  auto dist2 = [&](Eigen::Index i) { return (x.rowwise() - x.row(i)).rowwise().squaredNorm(); };
  centers.col(0) = x.row(pick(uniform01(rng))).transpose();
  Eigen::VectorXd d2 = (x.rowwise() - centers.col(0).transpose()).rowwise().squaredNorm();
  const int trials = 2 + static_cast<int>(std::log(static_cast<double>(k)));
  Eigen::VectorXd best_d2(n), cand(n);
  for (int c = 1; c < k; ++c) {
    const double total = d2.sum();
    best_d2 = d2;
    double best_potential = std::numeric_limits<double>::infinity();
    for (int trial = 0; trial < trials; ++trial) {
      Eigen::Index chosen = pick(uniform01(rng));
      if (total > 0.0) {
        double r = uniform01(rng) * total;
        chosen = n - 1;
        for (Eigen::Index i = 0; i < n; ++i) {
          r -= d2(i);
          if (r < 0.0 && d2(i) > 0.0) {
            chosen = i;
            break;
          }
        }
        while (d2(chosen) <= 0.0 && chosen > 0)
          --chosen;
      }
      cand = d2.cwiseMin(dist2(chosen));
      const double potential = cand.sum();
      if (potential < best_potential) {
        best_potential = potential;
        best_d2 = cand;
        centers.col(c) = x.row(chosen).transpose();
      }
    }
    d2 = best_d2;
  }
  return centers;
}

// Lloyd iterations from `centers` (D x K) on N x D data.
KmeansResult lloyd(const Eigen::MatrixXd& x, Eigen::MatrixXd& centers, int iters) {
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  const int k = static_cast<int>(centers.cols());
  KmeansResult res;
  std::vector<int>& labels = res.labels;
  labels.assign(static_cast<std::size_t>(n), -1);
  Eigen::MatrixXd dist(n, k);
  Eigen::VectorXd best(n);
  Eigen::MatrixXd sum(d, k);
  Eigen::VectorXd count(k);
  // As scikit-learn's KMeans: stop once the centres move less than 1e-4 of the mean column
  // variance (summed squared shift), after a last assignment to the final centres.
  const double shift_tol = 1e-4 *
                           (x.rowwise() - x.colwise().mean()).colwise().squaredNorm().mean() /
                           static_cast<double>(n);
  bool last = false;
  for (int it = 0; it < std::max(iters, 1) || last; ++it) {
    // ||x - c||^2 = ||x||^2 - 2 x.c + ||c||^2, the cross term as one matrix product.
    dist.noalias() = -2.0 * x * centers;
    dist.rowwise() += centers.colwise().squaredNorm();
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      int b = 0;
      for (int c = 1; c < k; ++c) {
        if (dist(i, c) < dist(i, b))
          b = c;
      }
      if (labels[static_cast<std::size_t>(i)] != b) {
        labels[static_cast<std::size_t>(i)] = b;
        changed = true;
      }
    }
    if (!changed || last)
      break;
    sum.setZero();
    count.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.col(labels[static_cast<std::size_t>(i)]) += x.row(i).transpose();
      count(labels[static_cast<std::size_t>(i)]) += 1.0;
    }
    double shift = 0.0;
    for (int c = 0; c < k; ++c) {
      if (count(c) > 0.0) {  // empty: keep the centre
        shift += (sum.col(c) / count(c) - centers.col(c)).squaredNorm();
        centers.col(c) = sum.col(c) / count(c);
      }
    }
    last = shift <= shift_tol;
  }
  double inertia = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    inertia +=
        (x.row(i).transpose() - centers.col(labels[static_cast<std::size_t>(i)])).squaredNorm();
  }
  res.inertia = inertia;
  return res;
}

// k-means++ seeding followed by Lloyd iterations on N x D data.
KmeansResult kmeans(const Eigen::MatrixXd& x, int k, int iters, std::mt19937_64& rng) {
  Eigen::MatrixXd centers = seedCentres(x, k, rng);
  return lloyd(x, centers, iters);
}

// One split-and-merge move: components i and j merge into i; component s splits into s and j.
struct SplitMerge {
  int i = 0;
  int j = 0;
  int s = 0;
};

// Candidate moves, best first (Ueda et al. 2000): pairs by the overlap of their
// responsibilities r_i . r_j; for each pair the other component that fits its own samples
// worst (largest mean -log N(x_n | s) under r_s, a broad or misplaced component) is split.
std::vector<SplitMerge> splitMergeCandidates(const Eigen::MatrixXd& resp, const Eigen::VectorXd& ll,
                                             const Params& p, int max_candidates) {
  const int kk = p.k();
  const Eigen::MatrixXd overlap = resp.transpose() * resp;  // K x K
  // log N(x_n | k) = log r_nk + log p(x_n) - log w_k, where r_nk > 0.
  Eigen::VectorXd split_score(kk);
  for (int k = 0; k < kk; ++k) {
    double num = 0.0;
    double den = 0.0;
    for (Eigen::Index n = 0; n < resp.rows(); ++n) {
      const double r = resp(n, k);
      if (r > 0.0) {
        num -= r * (std::log(r) + ll(n) - std::log(p.w(k)));
        den += r;
      }
    }
    split_score(k) = den > 0.0 ? num / den : -std::numeric_limits<double>::infinity();
  }
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < kk; ++i) {
    for (int j = i + 1; j < kk; ++j)
      pairs.emplace_back(i, j);
  }
  std::stable_sort(pairs.begin(), pairs.end(), [&](const auto& a, const auto& b) {
    return overlap(a.first, a.second) > overlap(b.first, b.second);
  });
  std::vector<SplitMerge> out;
  for (const auto& [i, j] : pairs) {
    if (static_cast<int>(out.size()) >= max_candidates)
      break;
    int s = -1;
    for (int k = 0; k < kk; ++k) {
      if (k != i && k != j && (s < 0 || split_score(k) > split_score(s)))
        s = k;
    }
    out.push_back({i, j, s});
  }
  return out;
}

// Merged component: weight-averaged mean and covariance. Split: the two halves sit one
// standard deviation either side along the main axis, with that axis' variance shrunk to a
// quarter (the rest of the covariance kept), each with half the weight.
Params mergeAndSplit(const Params& p, const SplitMerge& mv, const Blocks& blocks) {
  Params q = p;
  const double w = p.w(mv.i) + p.w(mv.j);
  q.w(mv.i) = w;
  q.mu.col(mv.i) = (p.w(mv.i) * p.mu.col(mv.i) + p.w(mv.j) * p.mu.col(mv.j)) / w;
  q.cov[static_cast<std::size_t>(mv.i)] = (p.w(mv.i) * p.cov[static_cast<std::size_t>(mv.i)] +
                                           p.w(mv.j) * p.cov[static_cast<std::size_t>(mv.j)]) /
                                          w;
  const Eigen::MatrixXd& cs = p.cov[static_cast<std::size_t>(mv.s)];
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cs);
  const Eigen::Index top = cs.rows() - 1;  // eigenvalues ascending
  const double lambda = std::max(eig.eigenvalues()(top), 0.0);
  const Eigen::VectorXd axis = eig.eigenvectors().col(top);
  const Eigen::VectorXd step = std::sqrt(lambda) * axis;
  Eigen::MatrixXd half = cs - 0.75 * lambda * axis * axis.transpose();
  zeroOffBlocks(blocks, half);
  q.w(mv.s) = q.w(mv.j) = 0.5 * p.w(mv.s);
  q.mu.col(mv.j) = p.mu.col(mv.s) + step;
  q.mu.col(mv.s) = p.mu.col(mv.s) - step;
  q.cov[static_cast<std::size_t>(mv.s)] = half;
  q.cov[static_cast<std::size_t>(mv.j)] = half;
  return q;
}

void checkData(const Eigen::MatrixXd& data, const std::vector<int>& block_sizes,
               const GmmFitConfig& config) {
  if (data.rows() < 1 || data.cols() < 1) {
    throw std::invalid_argument("GMM fit: data must have at least one sample and one column");
  }
  if (!data.allFinite())
    throw std::invalid_argument("GMM fit: data contain NaN or inf");
  int sum = 0;
  for (int s : block_sizes) {
    if (s < 1)
      throw std::invalid_argument("GMM fit: block sizes must be positive");
    sum += s;
  }
  if (sum != data.cols()) {
    throw std::invalid_argument("GMM fit: block sizes do not add up to the data dimension");
  }
  if (config.k < 1)
    throw std::invalid_argument("GMM fit: k must be >= 1");
  if (config.max_iter < 0)
    throw std::invalid_argument("GMM fit: max_iter must be >= 0");
  if (!(config.tol >= 0.0))
    throw std::invalid_argument("GMM fit: tol must be >= 0");
  if (!(config.reg_covar >= 0.0))
    throw std::invalid_argument("GMM fit: reg_covar must be >= 0");
  if (config.n_init < 1)
    throw std::invalid_argument("GMM fit: n_init must be >= 1");
  if (config.kmeans_n_init < 1)
    throw std::invalid_argument("GMM fit: kmeans_n_init must be >= 1");
  if (config.split_merge_candidates < 0 || config.split_merge_rounds < 0) {
    throw std::invalid_argument(
        "GMM fit: split_merge_candidates and split_merge_rounds must be >= 0");
  }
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
      if (data(a, j) != data(b, j))
        return data(a, j) < data(b, j);
    }
    return false;
  };
  std::sort(idx.begin(), idx.end(), less);
  int distinct = 1;
  for (std::size_t i = 1; i < idx.size(); ++i) {
    if (less(idx[i - 1], idx[i]))
      ++distinct;
  }
  return distinct;
}

Blocks makeBlocks(const std::vector<int>& block_sizes) {
  Blocks blocks;
  for (int o = 0; int s : block_sizes) {
    blocks.offset.push_back(o);
    blocks.size.push_back(s);
    o += s;
  }
  return blocks;
}

// Degenerate data: duplicates are reported, K is reduced to the number of distinct points.
int usableK(const Eigen::MatrixXd& data, const GmmFitConfig& config, GmmFitResult& result) {
  const int distinct = countDistinct(data);
  result.duplicate_points = static_cast<int>(data.rows()) - distinct;
  if (result.duplicate_points > 0) {
    result.events.push_back(std::to_string(result.duplicate_points) + " duplicate samples");
  }
  const int k = std::min(config.k, distinct);
  if (k < config.k) {
    result.events.push_back("only " + std::to_string(distinct) + " distinct samples for K = " +
                            std::to_string(config.k) + ": K reduced to " + std::to_string(k));
  }
  return k;
}

// The covariance regularisation added to every diagonal: reg_covar plus reg_covar_dims.
Eigen::VectorXd regularisation(const GmmFitConfig& config, Eigen::Index d) {
  Eigen::VectorXd reg = Eigen::VectorXd::Constant(d, config.reg_covar);
  if (!config.reg_covar_dims.empty())
    reg += Eigen::Map<const Eigen::VectorXd>(config.reg_covar_dims.data(), d);
  return reg;
}

// The data's block-diagonal covariance, regularised: a re-seeded component starts from it.
Eigen::MatrixXd globalCovariance(const Eigen::MatrixXd& x, const Blocks& blocks,
                                 const Eigen::VectorXd& reg) {
  const Eigen::RowVectorXd mean = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - mean;
  Eigen::MatrixXd global_cov = centred.transpose() * centred / static_cast<double>(x.rows());
  zeroOffBlocks(blocks, global_cov);
  global_cov.diagonal() += reg;
  return global_cov;
}

// What every EM run of one fit shares: data, settings, scratch, and the responsibilities and
// per-sample log-likelihoods that the last E-step left.
struct EmRun {
  const Eigen::MatrixXd& x;
  const Blocks& blocks;
  const GmmFitConfig& config;
  const Eigen::VectorXd& reg;
  const Eigen::MatrixXd& global_cov;
  int max_reseeds;
  Counters& counters;
  Workspace& ws;
  Eigen::MatrixXd& resp;
  Eigen::VectorXd& ll;
};

// One EM run's mean log-likelihood per E-step, whether it met tol, and its M-steps.
struct EmTrace {
  std::vector<double> history;
  bool converged = false;
  int iterations = 0;
};

// EM from `q` until tol or max_iter; leaves resp and ll of the final E-step.
void runEm(EmRun& em, Params& q, EmTrace& trace) {
  trace.history.clear();
  trace.converged = false;
  trace.iterations = 0;
  double prev = 0.0;
  for (int it = 0;; ++it) {
    const double mean_ll =
        eStep(em.x, em.blocks, q, em.config.reg_covar, &em.counters, em.ws, em.resp, em.ll);
    trace.history.push_back(mean_ll);
    if (it > 0 && std::abs(mean_ll - prev) < em.config.tol) {
      trace.converged = true;
      break;
    }
    if (it == em.config.max_iter)
      break;
    prev = mean_ll;
    mStep(em.x, em.blocks, em.resp, em.ll, em.reg, em.global_cov, em.max_reseeds, q, em.counters,
          em.ws);
    trace.iterations = it + 1;
  }
}

// Initial parameters: an M-step on a hard assignment, either equal bins of `init_column`
// (Calinon's time-based initialisation) or the best of kmeans_n_init k-means++ runs.
Params initialParams(EmRun& em, int k, int init_column, std::mt19937_64& rng) {
  const Eigen::MatrixXd& x = em.x;
  const Eigen::Index n = x.rows();
  const Eigen::Index d = x.cols();
  std::vector<int> labels;
  if (init_column >= 0) {
    // Equal bins of one column (Calinon's time-based initialisation).
    const double lo = x.col(init_column).minCoeff();
    const double span = x.col(init_column).maxCoeff() - lo;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = span > 0.0 ? (x(i, init_column) - lo) / span : 0.0;
      labels.push_back(std::clamp(static_cast<int>(u * k), 0, k - 1));
    }
  } else {
    // As scikit-learn's KMeans(n_init): several k-means++ runs, the lowest inertia wins.
    double best_inertia = std::numeric_limits<double>::infinity();
    for (int restart = 0; restart < em.config.kmeans_n_init; ++restart) {
      KmeansResult km = kmeans(x, k, em.config.kmeans_iter, rng);
      if (km.inertia < best_inertia) {
        best_inertia = km.inertia;
        labels = std::move(km.labels);
      }
    }
  }
  em.resp = Eigen::MatrixXd::Zero(n, k);
  for (Eigen::Index i = 0; i < n; ++i)
    em.resp(i, labels[static_cast<std::size_t>(i)]) = 1.0;
  em.ll = Eigen::VectorXd::Zero(n);
  Params p{Eigen::VectorXd::Constant(k, 1.0 / k), Eigen::MatrixXd::Zero(d, k),
           std::vector<Eigen::MatrixXd>(static_cast<std::size_t>(k), em.global_cov)};
  mStep(x, em.blocks, em.resp, em.ll, em.reg, em.global_cov, em.max_reseeds, p, em.counters, em.ws);
  return p;
}

// Split-and-merge EM (Ueda et al. 2000): EM only climbs to the nearest optimum; moving a
// component from where two overlap to where one is too broad, then EM again, reaches optima
// that no restart from k-means++ may find. Kept only when the LL rises. Returns the moves kept.
int splitAndMerge(EmRun& em, Params& p, EmTrace& trace) {
  int split_merge_moves = 0;
  Eigen::MatrixXd best_resp = em.resp;
  Eigen::VectorXd best_ll_n = em.ll;
  EmTrace trial;
  for (int round = 0; round < em.config.split_merge_rounds; ++round) {
    const std::vector<SplitMerge> moves =
        splitMergeCandidates(best_resp, best_ll_n, p, em.config.split_merge_candidates);
    bool accepted = false;
    for (const SplitMerge& mv : moves) {
      Params q = mergeAndSplit(p, mv, em.blocks);
      runEm(em, q, trial);
      if (q.k() == p.k() && trial.history.back() > trace.history.back()) {
        p = std::move(q);
        std::swap(trace.history, trial.history);
        trace.converged = trial.converged;
        trace.iterations = trial.iterations;
        best_resp = em.resp;
        best_ll_n = em.ll;
        ++split_merge_moves;
        accepted = true;
        break;
      }
    }
    if (!accepted)
      break;
  }
  return split_merge_moves;
}

}  // namespace

void validateGmm(const Gmm& gmm) {
  const int k = gmm.numComponents();
  const int d = gmm.dimension();
  if (k < 1)
    throw std::invalid_argument("GMM: no components");
  if (d < 1)
    throw std::invalid_argument("GMM: dimension must be >= 1");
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
  if (!gmm.means.allFinite())
    throw std::invalid_argument("GMM: means must be finite");
  for (int i = 0; i < k; ++i) {
    const Eigen::MatrixXd& c = gmm.covariances[static_cast<std::size_t>(i)];
    const std::string which = "GMM: component " + std::to_string(i) + ": covariance ";
    if (c.rows() != d || c.cols() != d) {
      throw std::invalid_argument(which + "is " + std::to_string(c.rows()) + "x" +
                                  std::to_string(c.cols()) + ", expected " + std::to_string(d) +
                                  "x" + std::to_string(d));
    }
    if (!c.allFinite())
      throw std::invalid_argument(which + "is not finite");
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
                                " columns, model dimension is " + std::to_string(gmm.dimension()));
  }
  Params p{gmm.weights, gmm.means.transpose(), gmm.covariances};
  const Blocks blocks{{0}, {gmm.dimension()}};
  Workspace ws;
  ws.resize(data.rows(), data.cols());
  Eigen::MatrixXd resp;
  Eigen::VectorXd ll;
  eStep(data, blocks, p, 0.0, nullptr, ws, resp, ll);
  return ll;
}

double logLikelihood(const Gmm& gmm, const Eigen::MatrixXd& data) {
  return logDensity(gmm, data).sum();
}

int gmmParameterCount(int k, int d) {
  return k * d * (d + 1) / 2 + k * d + k - 1;
}

double bic(double log_likelihood, int parameter_count, int n) {
  return -2.0 * log_likelihood + static_cast<double>(parameter_count) * std::log(n);
}

namespace detail {

GmmFitResult fitBlockGmm(const Eigen::MatrixXd& data, const std::vector<int>& block_sizes,
                         const GmmFitConfig& config, int init_column) {
  checkData(data, block_sizes, config);
  if (init_column >= data.cols())
    throw std::invalid_argument("GMM fit: init_column out of range");
  GmmFitResult result;
  result.k_requested = config.k;
  const Eigen::Index n = data.rows();
  const Eigen::Index d = data.cols();
  const Blocks blocks = makeBlocks(block_sizes);
  const int k = usableK(data, config, result);

  const Eigen::MatrixXd& x = data;  // N x D, column-major: each column contiguous
  const Eigen::VectorXd reg = regularisation(config, d);
  const Eigen::MatrixXd global_cov = globalCovariance(x, blocks, reg);

  Workspace ws;
  ws.resize(n, d);
  Eigen::MatrixXd resp;
  Eigen::VectorXd ll;
  double best_ll = -std::numeric_limits<double>::infinity();
  // A deterministic initialisation needs only one run.
  const int n_init = init_column >= 0 ? 1 : config.n_init;
  for (int init = 0; init < n_init; ++init) {
    std::mt19937_64 rng(splitMix64(config.seed + static_cast<std::uint64_t>(init)));
    std::vector<std::string> events;
    Counters counters{0, 0, &events};
    EmRun em{x, blocks, config, reg, global_cov, 2 * k + 2, counters, ws, resp, ll};
    Params p = initialParams(em, k, init_column, rng);
    EmTrace trace;
    runEm(em, p, trace);
    // Not for the binned initialisation, whose components follow the time column by
    // construction.
    int split_merge_moves = 0;
    if (init_column < 0 && config.split_merge_candidates > 0 && p.k() >= 3)
      split_merge_moves = splitAndMerge(em, p, trace);
    result.reseeded_components += counters.reseeded;
    for (auto& e : events) {
      result.events.push_back((n_init > 1 ? "init " + std::to_string(init) + ": " : "") + e);
    }
    const double total = trace.history.back() * static_cast<double>(n);
    result.split_merge_moves += split_merge_moves;
    if (init == 0 || total > best_ll) {
      best_ll = total;
      result.model.weights = p.w;
      result.model.means = p.mu.transpose();
      result.model.covariances = p.cov;
      result.log_likelihood_history = std::move(trace.history);
      result.converged = trace.converged;
      result.iterations = trace.iterations;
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
                         const GmmFitConfig& config, int k_limit) {
  if (k_min < 1 || k_max < k_min) {
    throw std::invalid_argument("BIC selection: need 1 <= k_min <= k_max");
  }
  BicSelection sel;
  sel.k_max_requested = k_max;
  double best = std::numeric_limits<double>::infinity();
  // Past k_max only while the last K tried is still the best (BIC falling at the edge).
  for (int k = k_min; k <= k_max || (k <= k_limit && bicAtUpperEdge(sel.k.size(), sel.best_index));
       ++k) {
    sel.widened = sel.widened || k > k_max;
    GmmFitConfig c = config;
    c.k = k;
    GmmFitResult fit = fitGmm(data, c);
    const double b =
        bic(fit.log_likelihood, gmmParameterCount(fit.k_used, static_cast<int>(data.cols())),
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
  sel.at_upper_edge = bicAtUpperEdge(sel.k.size(), sel.best_index);
  return sel;
}

}  // namespace armscye
