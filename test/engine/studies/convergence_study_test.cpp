// The convergence criterion on hand-made metrics: deviations are the largest per-episode
// differences, the tolerance is checked per metric, an episode that did not run never counts as
// converged, and an axis converges from the coarsest value after which every finer one agrees
// (a coarse value that agrees by chance, with a disagreeing one between, does not count).
#include "engine/studies/convergence_study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace armscye {
namespace {

ConvergenceMetrics metrics(double whole, double gap_m, double penetration_m = 0.001) {
  ConvergenceMetrics m;
  m.ran = true;
  m.whole_arm_ratio = whole;
  m.upper_arm_ratio = whole / 2.0;
  m.seam_gap_m = gap_m;
  m.progress = whole;
  m.penetration_max_m = penetration_m;
  return m;
}

TEST(ConvergenceStudy, DeviationIsTheLargestPerEpisodeDifference) {
  const std::vector<ConvergenceMetrics> a = {metrics(0.50, 0.20), metrics(0.90, 0.05)};
  const std::vector<ConvergenceMetrics> b = {metrics(0.53, 0.21), metrics(0.80, 0.052)};
  const ConvergenceDeviation d = deviationFrom(a, b);
  EXPECT_TRUE(d.all_ran);
  EXPECT_NEAR(d.whole_arm_ratio, 0.10, 1e-12);  // the second episode's, not the first's
  EXPECT_NEAR(d.upper_arm_ratio, 0.05, 1e-12);
  EXPECT_NEAR(d.seam_gap_m, 0.01, 1e-12);
  EXPECT_NEAR(d.progress, 0.10, 1e-12);
  EXPECT_NEAR(d.penetration_m, 0.0, 1e-12);
  EXPECT_THROW(deviationFrom(a, {metrics(0.5, 0.2)}), std::invalid_argument);
  EXPECT_THROW(deviationFrom({}, {}), std::invalid_argument);
}

TEST(ConvergenceStudy, ToleranceIsCheckedPerMetric) {
  const ConvergenceTolerance tol;
  const std::vector<ConvergenceMetrics> ref = {metrics(0.50, 0.20)};
  EXPECT_TRUE(metricsOutside(deviationFrom({metrics(0.52, 0.205)}, ref), tol).empty());
  // 1.5 cm of seam gap is outside even though the ratios agree
  const auto gap = metricsOutside(deviationFrom({metrics(0.50, 0.215)}, ref), tol);
  ASSERT_EQ(gap.size(), 1u);
  EXPECT_EQ(gap[0], "seam_gap_m");
  const auto pen = metricsOutside(deviationFrom({metrics(0.50, 0.20, 0.004)}, ref), tol);
  ASSERT_EQ(pen.size(), 1u);
  EXPECT_EQ(pen[0], "penetration_max_m");
  EXPECT_NEAR(worstRelativeDeviation(deviationFrom({metrics(0.50, 0.215)}, ref), tol), 1.5, 1e-9);
}

TEST(ConvergenceStudy, AnEpisodeThatDidNotRunIsNeverConverged) {
  ConvergenceMetrics crashed;  // ran = false
  const ConvergenceDeviation d = deviationFrom({crashed}, {metrics(0.5, 0.2)});
  EXPECT_FALSE(d.all_ran);
  EXPECT_TRUE(std::isnan(d.seam_gap_m));
  ASSERT_EQ(metricsOutside(d, {}).size(), 1u);
  EXPECT_EQ(metricsOutside(d, {})[0], "not_run");
  EXPECT_TRUE(std::isnan(worstRelativeDeviation(d, {})));
}

TEST(ConvergenceStudy, AxisConvergesWhereEveryFinerValueAgrees) {
  // coarse -> fine: 0 agrees by chance, 1 does not, 2 and 3 agree with 4 (the finest)
  const std::vector<std::vector<ConvergenceMetrics>> axis = {{metrics(0.60, 0.10)},
                                                             {metrics(0.30, 0.30)},
                                                             {metrics(0.62, 0.105)},
                                                             {metrics(0.61, 0.098)},
                                                             {metrics(0.60, 0.10)}};
  const AxisVerdict v = judgeAxis(axis);
  ASSERT_EQ(v.within.size(), 5u);
  EXPECT_TRUE(v.within[0]);
  EXPECT_FALSE(v.within[1]);
  EXPECT_TRUE(v.within[2]);
  ASSERT_TRUE(v.converged_from.has_value());
  EXPECT_EQ(*v.converged_from, 2u);
  EXPECT_NEAR(v.deviations[1].whole_arm_ratio, 0.30, 1e-12);
  EXPECT_NEAR(v.deviations[4].whole_arm_ratio, 0.0, 0.0);
}

TEST(ConvergenceStudy, AxisWithoutARunAtTheFinestValueHasNoAnswer) {
  ConvergenceMetrics crashed;
  const AxisVerdict v = judgeAxis({{metrics(0.6, 0.1)}, {crashed}});
  EXPECT_FALSE(v.converged_from.has_value());
  EXPECT_FALSE(v.within[0]);
  EXPECT_THROW(judgeAxis({}), std::invalid_argument);
  EXPECT_THROW(judgeAxis({{metrics(0.6, 0.1)}, {}}), std::invalid_argument);
}

// The joint study's pick: the least cost among the settings within the tolerance of the finest,
// never one outside it however cheap, never one without a cost.
TEST(ConvergenceStudy, CheapestWithinSkipsCheaperSettingsOutsideTheTolerance) {
  const std::vector<ConvergenceMetrics> finest = {metrics(0.50, 0.20)};
  const std::vector<ConvergenceDeviation> d = {
      deviationFrom({metrics(0.30, 0.20)}, finest),   // cheapest, 0.2 of whole-arm ratio off
      deviationFrom({metrics(0.52, 0.205)}, finest),  // within, cost 0.4
      deviationFrom({metrics(0.51, 0.201)}, finest),  // within, cost NaN (did not time)
      deviationFrom({metrics(0.50, 0.195)}, finest),  // within, cost 0.3
      deviationFrom(finest, finest)};                 // the reference, cost 0.9
  const std::vector<double> cost = {0.1, 0.4, std::nan(""), 0.3, 0.9};
  EXPECT_EQ(cheapestWithin(d, cost), std::optional<std::size_t>(3));
  ConvergenceTolerance strict;
  strict.seam_gap_m = 0.001;  // of those with a cost, only the reference is within
  EXPECT_EQ(cheapestWithin(d, cost, strict), std::optional<std::size_t>(4));
  const ConvergenceDeviation none = deviationFrom({ConvergenceMetrics{}}, finest);
  EXPECT_FALSE(cheapestWithin({none}, {0.1}).has_value());
  EXPECT_THROW(cheapestWithin(d, {0.1}), std::invalid_argument);
}

// Episode trials: the same whole-arm ratio in every trial, the given seam gaps.
std::vector<ConvergenceMetrics> trials(const std::vector<double>& gaps_m, double whole = 0.5) {
  std::vector<ConvergenceMetrics> out;
  for (double g : gaps_m)
    out.push_back(metrics(whole, g));
  return out;
}

TEST(ConvergenceStudy, PairedDeviationCancelsTheDrawsOwnSpread) {
  // The draws move the seam gap by 20 cm; the setting moves it by 4 +- 0.5 mm in each draw.
  const std::vector<std::vector<ConvergenceMetrics>> ref = {trials({0.05, 0.25, 0.10, 0.20})};
  const std::vector<std::vector<ConvergenceMetrics>> set = {trials({0.0545, 0.2535, 0.104, 0.204})};
  const PairedDeviation p = pairedDeviationFrom(set, ref);
  EXPECT_TRUE(p.deviation.all_ran);
  EXPECT_NEAR(p.deviation.seam_gap_m, 0.004, 1e-12);
  // sd of the differences sqrt(5e-7 / 3), t_{0.975, 3} = 3.182446
  EXPECT_NEAR(p.half_width.seam_gap_m, 3.182446 * std::sqrt(5e-7 / 3.0) / 2.0, 1e-8);
  EXPECT_NEAR(p.deviation.whole_arm_ratio, 0.0, 1e-12);
  EXPECT_NEAR(p.half_width.whole_arm_ratio, 0.0, 1e-12);
  EXPECT_EQ(trialVerdict(p), TrialVerdict::within);
  // the deviation is deviationFrom's on the trial means
  const auto mean = [](const std::vector<ConvergenceMetrics>& t) {
    ConvergenceMetrics m = t.front();
    m.seam_gap_m = 0.0;
    for (const auto& x : t)
      m.seam_gap_m += x.seam_gap_m / static_cast<double>(t.size());
    return m;
  };
  EXPECT_NEAR(deviationFrom({mean(set[0])}, {mean(ref[0])}).seam_gap_m, p.deviation.seam_gap_m,
              1e-12);
}

TEST(ConvergenceStudy, TrialVerdictNeedsTheWholeIntervalOnOneSide) {
  const std::vector<std::vector<ConvergenceMetrics>> ref = {trials({0.20, 0.20, 0.20, 0.20})};
  // 2 cm in every draw: outside, whatever the trial count
  const PairedDeviation out = pairedDeviationFrom({trials({0.22, 0.22, 0.22, 0.22})}, ref);
  EXPECT_EQ(trialVerdict(out), TrialVerdict::outside);
  EXPECT_EQ(trialVerdictName(trialVerdict(out)), "outside");
  // 8 mm on average, 0 to 16 mm: inside the 1 cm on the mean, but the interval
  // (8 +- 11.6 mm) straddles it
  const PairedDeviation open = pairedDeviationFrom({trials({0.20, 0.216, 0.204, 0.212})}, ref);
  EXPECT_NEAR(open.deviation.seam_gap_m, 0.008, 1e-12);
  EXPECT_TRUE(metricsOutside(open.deviation, {}).empty());
  EXPECT_EQ(trialVerdict(open), TrialVerdict::undecided);
  EXPECT_EQ(trialVerdictName(TrialVerdict::undecided), "undecided");
  // a tighter tolerance than the interval's low end makes it outside
  ConvergenceTolerance strict;
  strict.seam_gap_m = 0.001;
  EXPECT_EQ(trialVerdict(pairedDeviationFrom({trials({0.22, 0.221, 0.219, 0.22})}, ref), strict),
            TrialVerdict::outside);
}

TEST(ConvergenceStudy, PairedHalfWidthIsTheEpisodeThatSetsTheDeviation) {
  const std::vector<std::vector<ConvergenceMetrics>> ref = {trials({0.20, 0.20, 0.20}),
                                                            trials({0.10, 0.10, 0.10})};
  // episode 0: 5 mm on average, widely spread; episode 1: 6 mm in every draw
  const PairedDeviation p =
      pairedDeviationFrom({trials({0.195, 0.215, 0.205}), trials({0.106, 0.106, 0.106})}, ref);
  EXPECT_NEAR(p.deviation.seam_gap_m, 0.006, 1e-12);
  EXPECT_NEAR(p.half_width.seam_gap_m, 0.0, 1e-12);
  EXPECT_EQ(trialVerdict(p), TrialVerdict::within);
}

TEST(ConvergenceStudy, PairedDeviationRefusesWhatItCannotPair) {
  const std::vector<std::vector<ConvergenceMetrics>> ref = {trials({0.20, 0.21})};
  std::vector<std::vector<ConvergenceMetrics>> crashed = {trials({0.20, 0.21})};
  crashed[0][1].ran = false;
  const PairedDeviation p = pairedDeviationFrom(crashed, ref);
  EXPECT_FALSE(p.deviation.all_ran);
  EXPECT_TRUE(std::isnan(p.deviation.seam_gap_m));
  EXPECT_TRUE(std::isnan(p.half_width.seam_gap_m));
  EXPECT_EQ(trialVerdict(p), TrialVerdict::not_run);
  EXPECT_EQ(trialVerdictName(TrialVerdict::not_run), "not_run");
  EXPECT_THROW(pairedDeviationFrom({trials({0.2})}, {trials({0.2})}), std::invalid_argument);
  EXPECT_THROW(pairedDeviationFrom({trials({0.2, 0.2, 0.2})}, ref), std::invalid_argument);
  EXPECT_THROW(pairedDeviationFrom(ref, {ref[0], ref[0]}), std::invalid_argument);
  EXPECT_THROW(pairedDeviationFrom({}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
