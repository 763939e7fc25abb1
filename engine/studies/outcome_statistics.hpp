// Statistics of experiment outcomes (pure functions, no physics): the mean of a continuous metric
// with a 95% interval (Student t; a seeded percentile bootstrap as a check), the paired comparison
// of two methods run on the same trials (exact McNemar test on the binary outcome, Wilcoxon
// signed-rank test and the mean paired difference with its t interval on the metric), and the
// success rate as a function of the threshold on the metric that defines success.
//
// No dependency beyond the standard library: the t quantiles come from the regularised incomplete
// beta function (continued fraction, Numerical Recipes' betacf; about 1e-12 relative) inverted by
// bisection, the binomial and signed-rank tails are exact sums. Inputs with NaN are the caller's
// to filter (the experiments drop trials without a metric before calling these).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/io/sweep_summary.hpp"

namespace armscye {

/// Two-sided 95% level of the intervals below.
inline constexpr double kConfidence95 = 0.95;

/// Regularised incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1].
double regularizedIncompleteBeta(double a, double b, double x);

/// Student t distribution function P(T <= t) with `df` > 0 degrees of freedom.
double studentTCdf(double t, double df);

/// The p-quantile of Student's t with `df` > 0 degrees of freedom, p in (0, 1); e.g.
/// studentTQuantile(0.975, 4) = 2.776445. std::invalid_argument outside the domain.
double studentTQuantile(double p, double df);

/// Standard normal distribution function.
double normalCdf(double z);

/// How a MeanInterval's bounds were found.
enum class IntervalMethod { student_t, bootstrap_percentile };
/// "student_t" | "bootstrap_percentile" (results.json's `interval`).
const char* intervalMethodName(IntervalMethod m);

/// A sample mean with a two-sided interval. NaN bounds where the sample cannot give one (n < 2
/// for the t interval); NaN mean for an empty sample.
struct MeanInterval {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;  ///< sample standard deviation (n - 1 in the denominator); 0 for n < 2
  double low = 0.0;
  double high = 0.0;
  IntervalMethod method = IntervalMethod::student_t;
};

/// The q-quantile (q in [0, 1]) with linear interpolation between order statistics (the
/// sample quantile of type 7: q (n - 1) counts from the smallest); NaN for an empty sample.
double linearQuantile(std::vector<double> values, double q);

/// Mean with the Student t interval mean +- t_{(1+level)/2, n-1} sd / sqrt(n).
MeanInterval meanWithTInterval(const std::vector<double>& values, double level = kConfidence95);

/// Mean with the percentile bootstrap interval: `resamples` resamples of the values with
/// replacement (indices from mt19937_64 seeded with `seed`, so the same inputs give the same
/// interval on every platform), the (1-level)/2 and (1+level)/2 quantiles of their means (linear
/// interpolation between order statistics). NaN bounds for an empty sample. The bounds lie
/// within the sample's range, so the mean of ratios in [0, 1] keeps its interval in [0, 1]
/// (a t interval does not: 0.9 +- 0.3 for a skewed sample).
MeanInterval meanWithBootstrapInterval(const std::vector<double>& values, int resamples = 2000,
                                       std::uint64_t seed = 1, double level = kConfidence95);

/// Exact McNemar test of two methods' binary outcomes on the same trials.
struct McNemarResult {
  std::size_t n = 0;         ///< pairs
  std::size_t both = 0;      ///< both succeed
  std::size_t only_a = 0;    ///< a succeeds, b fails (discordant)
  std::size_t only_b = 0;    ///< b succeeds, a fails (discordant)
  std::size_t neither = 0;   ///< both fail
  double p_two_sided = 1.0;  ///< 1 when there is no discordant pair
};

/// Two-sided exact McNemar test: under H0 the discordant pairs split Binomial(only_a + only_b,
/// 1/2); p = min(1, 2 P(X <= min(only_a, only_b))). std::invalid_argument when the sizes differ.
McNemarResult mcnemarExact(const std::vector<bool>& a, const std::vector<bool>& b);

/// Two-sided binomial tail used by mcnemarExact: min(1, 2 P(X <= min(k, n-k))), X ~ Bin(n, 1/2).
double binomialTwoSidedHalf(std::size_t k, std::size_t n);

/// Wilcoxon signed-rank test of the paired differences a_i - b_i.
struct WilcoxonResult {
  std::size_t n = 0;          ///< pairs given
  std::size_t n_nonzero = 0;  ///< pairs with a nonzero difference (the test's sample)
  double w_plus = 0.0;        ///< sum of the (mid)ranks of |d| over the positive differences
  double p_two_sided = 1.0;   ///< 1 when every difference is zero
  bool exact = true;          ///< exact distribution (true) or normal approximation (false)
};

/// Wilcoxon signed-rank test (Wilcoxon's zero handling: zero differences are dropped, the rest
/// ranked by |d| with midranks for ties). For n_nonzero <= exact_max_n the p-value is exact: the
/// permutation distribution of W+ over the 2^n sign assignments given the (mid)ranks, so it
/// stays exact with ties; p = min(1, 2 min(P(W+ <= w), P(W+ >= w))); exact_max_n is capped at 52
/// (the counts of sign assignments are exact in a double up to 2^53). Above, the normal
/// approximation with the tie-corrected variance n(n+1)(2n+1)/24 - sum(t^3 - t)/48 and a
/// continuity correction of 1/2. Differences within `tie_tolerance` of each other (or of zero)
/// count as tied. std::invalid_argument when the sizes differ.
WilcoxonResult wilcoxonSignedRank(const std::vector<double>& a, const std::vector<double>& b,
                                  std::size_t exact_max_n = 50, double tie_tolerance = 1e-12);

/// The paired comparison of two methods on the same trials (a_i and b_i: trial i).
struct PairedComparison {
  McNemarResult mcnemar;         ///< on the success flags
  WilcoxonResult wilcoxon;       ///< on the metric
  MeanInterval mean_difference;  ///< of a_i - b_i, Student t
};

/// McNemar on (success_a, success_b), Wilcoxon and the mean difference with its t interval on
/// (metric_a, metric_b); all four vectors hold one entry per trial.
PairedComparison comparePaired(const std::vector<bool>& success_a,
                               const std::vector<bool>& success_b,
                               const std::vector<double>& metric_a,
                               const std::vector<double>& metric_b);

/// One point of a rate-vs-threshold curve: success defined as metric >= threshold.
struct ThresholdRate {
  double threshold = 0.0;
  std::size_t n = 0;
  std::size_t successes = 0;
  double rate = 0.0;  ///< successes / n; 0 for n = 0
  WilsonInterval wilson;
};

/// The success rate (with its Wilson 95% interval) at each threshold, in the given order.
std::vector<ThresholdRate> rateVsThreshold(const std::vector<double>& metric,
                                           const std::vector<double>& thresholds);

}  // namespace armscye
