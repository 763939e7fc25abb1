#include "engine/studies/outcome_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace armscye {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Continued fraction of the incomplete beta function (modified Lentz; Numerical Recipes 6.4).
double betaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 1000;
  constexpr double kEps = 1e-15;
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::abs(d) < kTiny)
    d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    d = std::abs(d) < kTiny ? kTiny : d;
    c = 1.0 + aa / c;
    c = std::abs(c) < kTiny ? kTiny : c;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    d = std::abs(d) < kTiny ? kTiny : d;
    c = 1.0 + aa / c;
    c = std::abs(c) < kTiny ? kTiny : c;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < kEps)
      break;
  }
  return h;
}

// Uniform in [0, 1) from the top 53 bits (the same on every standard library).
double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Type-7 quantile (linear between order statistics) of sorted values.
double sortedQuantile(const std::vector<double>& sorted, double q) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

void checkLevel(double level) {
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("confidence level must be in (0, 1), got " + std::to_string(level));
}

// The signed ranks of the nonzero differences: doubled (mid)ranks, so ties stay integers, with
// the sign of each difference and the sizes of the tie groups.
struct SignedRanks {
  std::vector<long long> doubled_rank;
  std::vector<bool> positive;
  std::vector<std::size_t> tie_sizes;
};

SignedRanks signedRanks(const std::vector<double>& d, double tol) {
  std::vector<double> nz;
  for (double v : d)
    if (std::abs(v) > tol)
      nz.push_back(v);
  std::sort(nz.begin(), nz.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
  SignedRanks r;
  r.doubled_rank.resize(nz.size());
  r.positive.resize(nz.size());
  for (std::size_t i = 0; i < nz.size();) {
    std::size_t j = i;
    while (j + 1 < nz.size() && std::abs(nz[j + 1]) - std::abs(nz[j]) <= tol)
      ++j;
    // ranks i+1 .. j+1 share their mean; doubled: i + j + 2
    for (std::size_t k = i; k <= j; ++k) {
      r.doubled_rank[k] = static_cast<long long>(i) + static_cast<long long>(j) + 2;
      r.positive[k] = nz[k] > 0.0;
    }
    r.tie_sizes.push_back(j - i + 1);
    i = j + 1;
  }
  return r;
}

// Exact two-sided p of the doubled W+ given the doubled ranks: the number of sign assignments
// with each sum, by dynamic programming (counts stay exact in a double up to 2^53).
double exactSignedRankP(const std::vector<long long>& doubled_rank, long long w2) {
  const long long total = std::accumulate(doubled_rank.begin(), doubled_rank.end(), 0LL);
  std::vector<double> count(static_cast<std::size_t>(total) + 1, 0.0);
  count[0] = 1.0;
  long long reach = 0;
  for (long long r : doubled_rank) {
    for (long long s = reach; s >= 0; --s)
      count[static_cast<std::size_t>(s + r)] += count[static_cast<std::size_t>(s)];
    reach += r;
  }
  const double all = std::ldexp(1.0, static_cast<int>(doubled_rank.size()));
  double below = 0.0, above = 0.0;
  for (long long s = 0; s <= total; ++s) {
    if (s <= w2)
      below += count[static_cast<std::size_t>(s)];
    if (s >= w2)
      above += count[static_cast<std::size_t>(s)];
  }
  return std::min(1.0, 2.0 * std::min(below, above) / all);
}

}  // namespace

double regularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0 && b > 0.0) || !(x >= 0.0 && x <= 1.0))
    throw std::invalid_argument("regularizedIncompleteBeta: need a, b > 0 and x in [0, 1]");
  if (x == 0.0 || x == 1.0)
    return x;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  // The continued fraction converges fast below (a+1)/(a+b+2); above, use the symmetry.
  if (x < (a + 1.0) / (a + b + 2.0))
    return front * betaContinuedFraction(a, b, x) / a;
  return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

double studentTCdf(double t, double df) {
  if (!(df > 0.0))
    throw std::invalid_argument("studentTCdf: df must be > 0");
  if (std::isinf(t))
    return t > 0 ? 1.0 : 0.0;
  const double tail = 0.5 * regularizedIncompleteBeta(0.5 * df, 0.5, df / (df + t * t));
  return t > 0.0 ? 1.0 - tail : tail;
}

double studentTQuantile(double p, double df) {
  if (!(p > 0.0 && p < 1.0) || !(df > 0.0))
    throw std::invalid_argument("studentTQuantile: need p in (0, 1) and df > 0");
  if (p < 0.5)
    return -studentTQuantile(1.0 - p, df);
  if (p == 0.5)
    return 0.0;
  double lo = 0.0, hi = 1.0;
  while (studentTCdf(hi, df) < p)
    hi *= 2.0;
  // Bisection: the CDF is monotone; 200 halvings reach the double resolution of any bracket.
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (studentTCdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double normalCdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

const char* intervalMethodName(IntervalMethod m) {
  return m == IntervalMethod::bootstrap_percentile ? "bootstrap_percentile" : "student_t";
}

MeanInterval meanWithTInterval(const std::vector<double>& values, double level) {
  checkLevel(level);
  MeanInterval m;
  m.n = values.size();
  if (m.n == 0)
    return {0, kNaN, kNaN, kNaN, kNaN};
  const double n = static_cast<double>(m.n);
  m.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  if (m.n < 2) {
    m.low = m.high = kNaN;
    return m;
  }
  double ss = 0.0;
  for (double v : values)
    ss += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(ss / (n - 1.0));
  const double half = studentTQuantile(0.5 * (1.0 + level), n - 1.0) * m.sd / std::sqrt(n);
  m.low = m.mean - half;
  m.high = m.mean + half;
  return m;
}

double linearQuantile(std::vector<double> values, double q) {
  if (values.empty())
    return std::numeric_limits<double>::quiet_NaN();
  if (!(q >= 0.0 && q <= 1.0))
    throw std::invalid_argument("linearQuantile: q must lie in [0, 1]");
  std::sort(values.begin(), values.end());
  const double h = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

MeanInterval meanWithBootstrapInterval(const std::vector<double>& values, int resamples,
                                       std::uint64_t seed, double level) {
  checkLevel(level);
  if (resamples < 1)
    throw std::invalid_argument("meanWithBootstrapInterval: resamples must be >= 1");
  MeanInterval m = meanWithTInterval(values, level);
  m.method = IntervalMethod::bootstrap_percentile;
  if (m.n == 0)
    return m;
  std::mt19937_64 rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  const double n = static_cast<double>(m.n);
  for (double& mean : means) {
    double sum = 0.0;
    for (std::size_t i = 0; i < m.n; ++i)
      sum += values[std::min(m.n - 1, static_cast<std::size_t>(unit(rng) * n))];
    mean = sum / n;
  }
  std::sort(means.begin(), means.end());
  m.low = sortedQuantile(means, 0.5 * (1.0 - level));
  m.high = sortedQuantile(means, 0.5 * (1.0 + level));
  return m;
}

double binomialTwoSidedHalf(std::size_t k, std::size_t n) {
  if (k > n)
    throw std::invalid_argument("binomialTwoSidedHalf: k > n");
  if (n == 0)
    return 1.0;
  const std::size_t m = std::min(k, n - k);
  const double nn = static_cast<double>(n);
  double tail = 0.0;
  for (std::size_t i = 0; i <= m; ++i) {
    const double ii = static_cast<double>(i);
    tail += std::exp(std::lgamma(nn + 1.0) - std::lgamma(ii + 1.0) - std::lgamma(nn - ii + 1.0) -
                     nn * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

McNemarResult mcnemarExact(const std::vector<bool>& a, const std::vector<bool>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("mcnemarExact: the two methods have different trial counts");
  McNemarResult r;
  r.n = a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] && b[i])
      ++r.both;
    else if (a[i])
      ++r.only_a;
    else if (b[i])
      ++r.only_b;
    else
      ++r.neither;
  }
  r.p_two_sided = binomialTwoSidedHalf(r.only_a, r.only_a + r.only_b);
  return r;
}

WilcoxonResult wilcoxonSignedRank(const std::vector<double>& a, const std::vector<double>& b,
                                  std::size_t exact_max_n, double tie_tolerance) {
  if (a.size() != b.size())
    throw std::invalid_argument("wilcoxonSignedRank: the two methods have different trial counts");
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    d[i] = a[i] - b[i];
  const SignedRanks sr = signedRanks(d, tie_tolerance);
  WilcoxonResult r;
  r.n = a.size();
  r.n_nonzero = sr.doubled_rank.size();
  long long w2 = 0;
  for (std::size_t i = 0; i < sr.doubled_rank.size(); ++i)
    if (sr.positive[i])
      w2 += sr.doubled_rank[i];
  r.w_plus = 0.5 * static_cast<double>(w2);
  if (r.n_nonzero == 0)
    return r;
  r.exact = r.n_nonzero <= std::min<std::size_t>(exact_max_n, 52);
  if (r.exact) {
    r.p_two_sided = exactSignedRankP(sr.doubled_rank, w2);
    return r;
  }
  const double n = static_cast<double>(r.n_nonzero);
  double ties = 0.0;
  for (std::size_t t : sr.tie_sizes)
    ties += std::pow(static_cast<double>(t), 3) - static_cast<double>(t);
  const double var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - ties / 48.0;
  if (var <= 0.0)
    return r;
  const double z = std::max(0.0, std::abs(r.w_plus - n * (n + 1.0) / 4.0) - 0.5) / std::sqrt(var);
  r.p_two_sided = std::min(1.0, 2.0 * (1.0 - normalCdf(z)));
  return r;
}

PairedComparison comparePaired(const std::vector<bool>& success_a,
                               const std::vector<bool>& success_b,
                               const std::vector<double>& metric_a,
                               const std::vector<double>& metric_b) {
  if (metric_a.size() != metric_b.size())
    throw std::invalid_argument("comparePaired: the two methods have different trial counts");
  PairedComparison c;
  c.mcnemar = mcnemarExact(success_a, success_b);
  c.wilcoxon = wilcoxonSignedRank(metric_a, metric_b);
  std::vector<double> diff(metric_a.size());
  for (std::size_t i = 0; i < diff.size(); ++i)
    diff[i] = metric_a[i] - metric_b[i];
  c.mean_difference = meanWithTInterval(diff);
  return c;
}

std::vector<ThresholdRate> rateVsThreshold(const std::vector<double>& metric,
                                           const std::vector<double>& thresholds) {
  std::vector<ThresholdRate> curve;
  curve.reserve(thresholds.size());
  for (double th : thresholds) {
    ThresholdRate r;
    r.threshold = th;
    r.n = metric.size();
    r.successes = static_cast<std::size_t>(
        std::count_if(metric.begin(), metric.end(), [th](double v) { return v >= th; }));
    r.rate = r.n ? static_cast<double>(r.successes) / static_cast<double>(r.n) : 0.0;
    r.wilson = wilsonInterval(r.successes, r.n);
    curve.push_back(r);
  }
  return curve;
}

}  // namespace armscye
