// Unit tests of the outcome statistics against textbook tables and hand-computed values: t
// quantiles (any t table), the t interval of a small sample, exact binomial tails of McNemar's
// test, the exact signed-rank distribution (Hollander & Wolfe's paired example, R's
// wilcox.test), its brute-force enumeration with ties, and the normal approximation.
#include "engine/studies/outcome_statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace armscye {
namespace {

TEST(OutcomeStatistics, LinearQuantileInterpolatesBetweenOrderStatistics) {
  EXPECT_TRUE(std::isnan(linearQuantile({}, 0.5)));
  EXPECT_EQ(linearQuantile({7.0}, 0.9), 7.0);
  // sorted 1 2 3 4: the median halfway between 2 and 3; p90 at 0.9 * 3 = 2.7 -> 3.7
  EXPECT_DOUBLE_EQ(linearQuantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(linearQuantile({4.0, 1.0, 3.0, 2.0}, 0.9), 3.7);
  EXPECT_EQ(linearQuantile({4.0, 1.0, 3.0, 2.0}, 0.0), 1.0);
  EXPECT_EQ(linearQuantile({4.0, 1.0, 3.0, 2.0}, 1.0), 4.0);
  EXPECT_THROW(linearQuantile({1.0}, 1.5), std::invalid_argument);
}

TEST(OutcomeStatistics, StudentTQuantilesMatchTheTables) {
  // two-sided 95% critical values t_{0.975, df}
  EXPECT_NEAR(studentTQuantile(0.975, 1), 12.706204736, 1e-7);
  EXPECT_NEAR(studentTQuantile(0.975, 2), 4.302652730, 1e-8);
  EXPECT_NEAR(studentTQuantile(0.975, 4), 2.776445105, 1e-8);
  EXPECT_NEAR(studentTQuantile(0.975, 5), 2.570581836, 1e-8);
  EXPECT_NEAR(studentTQuantile(0.975, 10), 2.228138852, 1e-8);
  EXPECT_NEAR(studentTQuantile(0.975, 30), 2.042272456, 1e-8);
  EXPECT_NEAR(studentTQuantile(0.995, 9), 3.249835542, 1e-8);
  EXPECT_NEAR(studentTQuantile(0.95, 20), 1.724718243, 1e-8);
  // towards the normal for many degrees of freedom; symmetric; the median is 0
  EXPECT_NEAR(studentTQuantile(0.975, 1e7), 1.959963985, 1e-6);
  EXPECT_NEAR(studentTQuantile(0.025, 4), -2.776445105, 1e-8);
  EXPECT_EQ(studentTQuantile(0.5, 3), 0.0);
  // df = 1 is Cauchy: F(t) = 1/2 + atan(t)/pi
  EXPECT_NEAR(studentTCdf(1.0, 1), 0.75, 1e-12);
  EXPECT_NEAR(studentTCdf(-3.0, 1), 0.5 + std::atan(-3.0) / M_PI, 1e-12);
  EXPECT_THROW(studentTQuantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(studentTQuantile(0.5, 0), std::invalid_argument);
}

TEST(OutcomeStatistics, IncompleteBetaHasClosedFormsWhereTheyExist) {
  // I_x(1, b) = 1 - (1-x)^b, I_x(a, 1) = x^a, I_x(a, a) at 1/2 = 1/2
  EXPECT_NEAR(regularizedIncompleteBeta(1.0, 3.0, 0.2), 1.0 - std::pow(0.8, 3), 1e-13);
  EXPECT_NEAR(regularizedIncompleteBeta(2.5, 1.0, 0.7), std::pow(0.7, 2.5), 1e-13);
  EXPECT_NEAR(regularizedIncompleteBeta(4.0, 4.0, 0.5), 0.5, 1e-13);
  EXPECT_EQ(regularizedIncompleteBeta(2.0, 3.0, 0.0), 0.0);
  EXPECT_EQ(regularizedIncompleteBeta(2.0, 3.0, 1.0), 1.0);
}

TEST(OutcomeStatistics, TIntervalOfASmallSampleByHand) {
  // 1..5: mean 3, sd sqrt(2.5), se sqrt(0.5); half width t_{0.975,4} * sqrt(0.5) = 1.963243
  const MeanInterval m = meanWithTInterval({1, 2, 3, 4, 5});
  EXPECT_EQ(m.n, 5u);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.sd, std::sqrt(2.5), 1e-14);
  EXPECT_NEAR(m.low, 3.0 - 1.963243161, 1e-8);
  EXPECT_NEAR(m.high, 3.0 + 1.963243161, 1e-8);
  // one value: a mean, no interval; none: nothing
  const MeanInterval one = meanWithTInterval({0.7});
  EXPECT_DOUBLE_EQ(one.mean, 0.7);
  EXPECT_TRUE(std::isnan(one.low) && std::isnan(one.high));
  EXPECT_TRUE(std::isnan(meanWithTInterval({}).mean));
  // a constant sample has a zero-width interval
  const MeanInterval flat = meanWithTInterval({0.4, 0.4, 0.4});
  EXPECT_DOUBLE_EQ(flat.low, 0.4);
  EXPECT_DOUBLE_EQ(flat.high, 0.4);
}

TEST(OutcomeStatistics, BootstrapIsSeededAndAgreesWithTOnANormalSample) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.6, 0.1);
  std::vector<double> v(200);
  for (double& x : v)
    x = normal(rng);
  const MeanInterval t = meanWithTInterval(v);
  const MeanInterval b1 = meanWithBootstrapInterval(v, 4000, 7);
  const MeanInterval b2 = meanWithBootstrapInterval(v, 4000, 7);
  EXPECT_EQ(b1.low, b2.low);  // deterministic
  EXPECT_EQ(b1.high, b2.high);
  EXPECT_DOUBLE_EQ(b1.mean, t.mean);
  const double half = 0.5 * (t.high - t.low);
  EXPECT_NEAR(b1.low, t.low, 0.15 * half);
  EXPECT_NEAR(b1.high, t.high, 0.15 * half);
  const MeanInterval flat = meanWithBootstrapInterval({0.3, 0.3}, 100, 1);
  EXPECT_DOUBLE_EQ(flat.low, 0.3);
  EXPECT_DOUBLE_EQ(flat.high, 0.3);
}

TEST(OutcomeStatistics, ExactBinomialTailsByHand) {
  // 1 of 10 discordant pairs one way: 2 (1 + 10) / 1024
  EXPECT_NEAR(binomialTwoSidedHalf(1, 10), 22.0 / 1024.0, 1e-14);
  EXPECT_NEAR(binomialTwoSidedHalf(9, 10), 22.0 / 1024.0, 1e-14);
  // 0 of 5: 2 / 32; the balanced split and no pair at all: 1
  EXPECT_NEAR(binomialTwoSidedHalf(0, 5), 0.0625, 1e-14);
  EXPECT_EQ(binomialTwoSidedHalf(5, 10), 1.0);
  EXPECT_EQ(binomialTwoSidedHalf(0, 0), 1.0);
  // 2 of 12: 2 (1 + 12 + 66) / 4096
  EXPECT_NEAR(binomialTwoSidedHalf(2, 12), 158.0 / 4096.0, 1e-14);
}

TEST(OutcomeStatistics, McNemarCountsTheDiscordantPairs) {
  //            a: S S S S F F F S S F
  //            b: S F F F F S F F F F
  const std::vector<bool> a = {true, true, true, true, false, false, false, true, true, false};
  const std::vector<bool> b = {true, false, false, false, false, true, false, false, false, false};
  const McNemarResult r = mcnemarExact(a, b);
  EXPECT_EQ(r.n, 10u);
  EXPECT_EQ(r.both, 1u);
  EXPECT_EQ(r.only_a, 5u);
  EXPECT_EQ(r.only_b, 1u);
  EXPECT_EQ(r.neither, 3u);
  EXPECT_NEAR(r.p_two_sided, 2.0 * 7.0 / 64.0, 1e-14);  // Bin(6, 1/2): P(X <= 1) = 7/64
  // the same outcomes for both: no evidence either way
  EXPECT_EQ(mcnemarExact(a, a).p_two_sided, 1.0);
  EXPECT_THROW(mcnemarExact(a, {true}), std::invalid_argument);
}

TEST(OutcomeStatistics, WilcoxonMatchesHollanderWolfe) {
  // Hollander & Wolfe (1973), p. 29: Hamilton depression scale before (x) and after (y); R:
  // wilcox.test(x, y, paired = TRUE) gives V = 40, p-value = 0.03906 (exact; = 2 * 10 / 512).
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const WilcoxonResult r = wilcoxonSignedRank(x, y);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.n_nonzero, 9u);
  EXPECT_DOUBLE_EQ(r.w_plus, 40.0);
  EXPECT_NEAR(r.p_two_sided, 20.0 / 512.0, 1e-14);
  // swapping the methods mirrors W+ and keeps p
  const WilcoxonResult s = wilcoxonSignedRank(y, x);
  EXPECT_DOUBLE_EQ(s.w_plus, 5.0);
  EXPECT_NEAR(s.p_two_sided, r.p_two_sided, 1e-14);
}

TEST(OutcomeStatistics, WilcoxonDropsZerosAndAllOneSignGivesTheSmallestP) {
  // 10 positive differences: p = 2 / 2^10; a zero difference is dropped
  std::vector<double> a, b;
  for (int i = 1; i <= 10; ++i) {
    a.push_back(0.1 * i);
    b.push_back(0.0);
  }
  a.push_back(0.5);
  b.push_back(0.5);
  const WilcoxonResult r = wilcoxonSignedRank(a, b);
  EXPECT_EQ(r.n, 11u);
  EXPECT_EQ(r.n_nonzero, 10u);
  EXPECT_DOUBLE_EQ(r.w_plus, 55.0);
  EXPECT_NEAR(r.p_two_sided, 2.0 / 1024.0, 1e-15);
  // every difference zero
  const WilcoxonResult z = wilcoxonSignedRank({0.3, 0.4}, {0.3, 0.4});
  EXPECT_EQ(z.n_nonzero, 0u);
  EXPECT_EQ(z.p_two_sided, 1.0);
}

TEST(OutcomeStatistics, WilcoxonWithTiesIsTheExactPermutationDistribution) {
  // d = +1, -1, +2, +2, +2, -3: |d| ranks 1.5, 1.5, 4, 4, 4, 6; W+ = 1.5 + 12 = 13.5.
  // Brute force over the 64 sign assignments of these midranks.
  const std::vector<double> a = {1, 0, 2, 2, 2, 0};
  const std::vector<double> b = {0, 1, 0, 0, 0, 3};
  const WilcoxonResult r = wilcoxonSignedRank(a, b);
  EXPECT_DOUBLE_EQ(r.w_plus, 13.5);
  const double ranks[6] = {1.5, 1.5, 4, 4, 4, 6};
  int le = 0, ge = 0;
  for (int mask = 0; mask < 64; ++mask) {
    double w = 0;
    for (int i = 0; i < 6; ++i)
      if (mask & (1 << i))
        w += ranks[i];
    le += w <= 13.5;
    ge += w >= 13.5;
  }
  EXPECT_NEAR(r.p_two_sided, std::min(1.0, 2.0 * std::min(le, ge) / 64.0), 1e-15);
}

TEST(OutcomeStatistics, WilcoxonNormalApproximationIsCloseToExactForLargerSamples) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.05, 0.2);
  std::vector<double> a(40), b(40, 0.0);
  for (double& x : a)
    x = std::round(normal(rng) * 20.0) / 20.0;  // coarse: plenty of ties
  const WilcoxonResult exact = wilcoxonSignedRank(a, b, 50);
  const WilcoxonResult approx = wilcoxonSignedRank(a, b, 10);
  EXPECT_TRUE(exact.exact);
  EXPECT_FALSE(approx.exact);
  EXPECT_DOUBLE_EQ(exact.w_plus, approx.w_plus);
  EXPECT_NEAR(approx.p_two_sided, exact.p_two_sided, 0.01);
}

TEST(OutcomeStatistics, PairedComparisonCombinesTheThree) {
  const PairedComparison c =
      comparePaired({true, true, false}, {false, true, false}, {0.9, 0.8, 0.5}, {0.6, 0.8, 0.4});
  EXPECT_EQ(c.mcnemar.only_a, 1u);
  EXPECT_EQ(c.wilcoxon.n_nonzero, 2u);
  EXPECT_NEAR(c.mean_difference.mean, (0.3 + 0.0 + 0.1) / 3.0, 1e-14);
  EXPECT_LT(c.mean_difference.low, c.mean_difference.mean);
  EXPECT_THROW(comparePaired({true}, {true}, {0.1}, {}), std::invalid_argument);
}

TEST(OutcomeStatistics, RateVsThresholdCountsMetricAtOrAboveEachThreshold) {
  const std::vector<double> m = {0.45, 0.5, 0.62, 0.7, 0.7, 0.85, 0.91, 1.0};
  const std::vector<ThresholdRate> c = rateVsThreshold(m, {0.5, 0.7, 0.9, 1.0, 1.1});
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].successes, 7u);  // 0.5 itself counts
  EXPECT_EQ(c[1].successes, 5u);
  EXPECT_EQ(c[2].successes, 2u);
  EXPECT_EQ(c[3].successes, 1u);
  EXPECT_EQ(c[4].successes, 0u);
  EXPECT_DOUBLE_EQ(c[1].rate, 5.0 / 8.0);
  const WilsonInterval w = wilsonInterval(5, 8);
  EXPECT_DOUBLE_EQ(c[1].wilson.low, w.low);
  EXPECT_DOUBLE_EQ(c[1].wilson.high, w.high);
  EXPECT_EQ(rateVsThreshold({}, {0.5})[0].n, 0u);
}

}  // namespace
}  // namespace armscye
