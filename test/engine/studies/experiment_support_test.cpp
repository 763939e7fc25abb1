// Unit tests of the experiments' shared code: tallies, perturbation determinism, report tables,
// scenario overrides and the episode runner's failure lines (fast: no long episodes).
#include "engine/studies/experiment_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>

#include "engine/io/csv_table.hpp"

namespace armscye {
namespace {

TEST(ExperimentSupport, TallyCountsLabelsAndRates) {
  const LabelTally t =
      tallyLabels({"success", "slip", "success", "collision", "success", "slip", "timeout"});
  EXPECT_EQ(t.n, 7u);
  EXPECT_EQ(t.successes, 3u);
  EXPECT_EQ(t.count("slip"), 2u);
  EXPECT_EQ(t.count("stuck_at_elbow"), 0u);
  EXPECT_DOUBLE_EQ(t.rate(), 3.0 / 7.0);
  ASSERT_TRUE(t.rateExcluding("slip").has_value());
  EXPECT_DOUBLE_EQ(*t.rateExcluding("slip"), 3.0 / 5.0);
  // the interval is Wilson's, around the rate
  const WilsonInterval w = t.wilson();
  const WilsonInterval ref = wilsonInterval(3, 7);
  EXPECT_DOUBLE_EQ(w.low, ref.low);
  EXPECT_DOUBLE_EQ(w.high, ref.high);
  EXPECT_LT(w.low, t.rate());
  EXPECT_GT(w.high, t.rate());
}

TEST(ExperimentSupport, TallyOfOnlySlipsHasNoRateExcludingSlips) {
  const LabelTally t = tallyLabels({"slip", "slip"});
  EXPECT_FALSE(t.rateExcluding("slip").has_value());
  const nlohmann::json j = tallyJson(t);
  EXPECT_TRUE(j["success_rate_excluding_slip"].is_null());
  EXPECT_EQ(j["labels"]["slip"], 2);
}

TEST(ExperimentSupport, TallySummariesCountsTheirOutcomes) {
  std::vector<EpisodeSummary> summaries(3);
  summaries[0].outcome = "success";
  summaries[1].outcome = kCrashedLabel;
  summaries[2].outcome = "slip";
  const LabelTally t = tallySummaries(summaries);
  EXPECT_EQ(t.n, 3u);
  EXPECT_EQ(t.successes, 1u);
  EXPECT_EQ(t.count(kCrashedLabel), 1u);
  EXPECT_EQ(t.count("slip"), 1u);
}

TEST(ExperimentSupport, PerturbationIsAPureFunctionOfSeedAndTrial) {
  const PerturbationConfig c;
  const Perturbation a = drawPerturbation(c, 42, 3);
  const Perturbation b = drawPerturbation(c, 42, 3);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.d_elbow_angle_deg, b.d_elbow_angle_deg);
  EXPECT_EQ(a.d_upper_arm_yaw_deg, b.d_upper_arm_yaw_deg);
  EXPECT_EQ(a.friction_scale, b.friction_scale);
  EXPECT_EQ(a.push_N, b.push_N);
  // another trial or seed draws differently
  const Perturbation other_trial = drawPerturbation(c, 42, 4);
  const Perturbation other_seed = drawPerturbation(c, 43, 3);
  EXPECT_NE(a.d_elbow_angle_deg, other_trial.d_elbow_angle_deg);
  EXPECT_NE(a.seed, other_trial.seed);
  EXPECT_NE(a.d_elbow_angle_deg, other_seed.d_elbow_angle_deg);
}

TEST(ExperimentSupport, PerturbationStaysInItsRanges) {
  PerturbationConfig c;
  for (int trial = 0; trial < 200; ++trial) {
    const Perturbation p = drawPerturbation(c, 7, trial);
    EXPECT_LE(std::abs(p.d_elbow_angle_deg), c.elbow_angle_deg);
    EXPECT_LE(std::abs(p.d_upper_arm_yaw_deg), c.upper_arm_yaw_deg);
    EXPECT_LE(std::abs(p.friction_scale - 1.0), c.friction_fraction);
    EXPECT_GE(std::abs(p.push_N), c.push_min_N);
    EXPECT_LE(std::abs(p.push_N), c.push_max_N);
    EXPECT_LT(p.seed, 1ULL << 53);
  }
}

TEST(ExperimentSupport, ApplyPerturbationChangesTheScenario) {
  Scenario s;
  s.scene.behaviour.mode = HumanMode::non_compliant;
  const double psi0 = s.scene.elbow_angle;
  const double mu_s0 = s.scene.material.mu_static;
  const double mu_k0 = s.scene.material.mu_kinetic;
  Perturbation p;
  p.seed = 99;
  p.d_elbow_angle_deg = 4.0;
  p.friction_scale = 1.1;
  p.push_N = -3.0;
  p.calibration_translation_m = 0.005;
  applyPerturbation(s, p);
  EXPECT_EQ(s.scene.seed, 99u);
  EXPECT_NEAR(s.scene.elbow_angle, psi0 + 4.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.scene.material.mu_static, mu_s0 * 1.1, 1e-12);
  EXPECT_NEAR(s.scene.material.mu_kinetic, mu_k0 * 1.1, 1e-12);
  EXPECT_DOUBLE_EQ(s.scene.calibration_noise_translation, 0.005);
  // sideways push: horizontal, 3 N, perpendicular to the upper arm's heading
  const Eigen::Vector3d f = s.scene.behaviour.W_push_force;
  EXPECT_NEAR(f.norm(), 3.0, 1e-12);
  EXPECT_NEAR(f.z(), 0.0, 1e-12);
  const Eigen::Vector3d heading(std::cos(s.scene.upper_arm_yaw), std::sin(s.scene.upper_arm_yaw),
                                0);
  EXPECT_NEAR(f.dot(heading), 0.0, 1e-12);
  // a compliant human gets no push
  Scenario c;
  applyPerturbation(c, p);
  EXPECT_EQ(c.scene.behaviour.W_push_force.norm(), 0.0);
}

TEST(ExperimentSupport, MarkdownTableFormat) {
  const std::string t = markdownTable({"a", "b"}, {{"1", "2"}, {"x", "y"}});
  EXPECT_EQ(t, "| a | b |\n|---|---|\n| 1 | 2 |\n| x | y |\n");
  EXPECT_THROW(markdownTable({"a", "b"}, {{"1"}}), std::invalid_argument);
  EXPECT_THROW(markdownTable({}, {}), std::invalid_argument);
}

TEST(ExperimentSupport, NumberFormatting) {
  EXPECT_EQ(fixed(1.23456, 2), "1.23");
  EXPECT_EQ(fixed(std::nan(""), 2), "-");
  EXPECT_EQ(percent(0.75), "75%");
  EXPECT_EQ(percent(0.125, 1), "12.5%");
  const LabelTally t = tallyLabels({"success", "success", "success", "slip"});
  const WilsonInterval w = wilsonInterval(3, 4);
  EXPECT_EQ(rateWithInterval(t), "75% [" + percent(w.low) + ", " + percent(w.high) + "]");
}

TEST(ExperimentSupport, RunEpisodesReportsSetupFailuresInJobOrder) {
  // Scenarios that cannot be built (an unreadable garment file, a bad policy) come back as
  // setup_failure summaries, in job order, without running any physics; a child that dies
  // comes back as crashed.
  std::vector<EpisodeJob> jobs(3);
  jobs[0].name = "bad_garment";
  jobs[0].scenario.scene.garment_file = "no_such_mesh.obj";
  jobs[0].scenario.policy.type = PolicyType::knot_path;
  jobs[0].scenario.policy.knots = {{0.0}, {0.0}, {0.0}};
  jobs[1].name = "bad_policy";
  jobs[1].params = {{"k", 1}};
  jobs[1].scenario.policy.file = "no_such_policy.json";
  jobs[1].prepare = [](Scenario& s) { s.scene.garment_file = "also_missing.obj"; };
  jobs[2].name = "dies";
  jobs[2].params = {{"k", 2}};
  jobs[2].prepare = [](Scenario&) { std::abort(); };
  EpisodeRunConfig rc;
  rc.workers = 2;
  rc.progress = false;
  const std::vector<EpisodeSummary> summaries = runEpisodes(jobs, rc);
  ASSERT_EQ(summaries.size(), 3u);
  EXPECT_EQ(summaries[0].name, "bad_garment");
  EXPECT_EQ(summaries[0].outcome, kSetupFailureLabel);
  EXPECT_FALSE(summaries[0].run.has_value());
  EXPECT_EQ(summaries[1].name, "bad_policy");
  EXPECT_EQ(summaries[1].outcome, kSetupFailureLabel);
  EXPECT_EQ(summaries[1].params, nlohmann::json({{"k", 1}}));
  EXPECT_FALSE(summaries[1].detail.empty());
  EXPECT_EQ(summaries[2].name, "dies");
  EXPECT_EQ(summaries[2].outcome, kCrashedLabel);
  EXPECT_EQ(summaries[2].params, nlohmann::json({{"k", 2}}));
  EXPECT_FALSE(summaries[2].run.has_value());
}

// A summary with a run whose progress_final is `progress` (or no run, for a crash).
EpisodeSummary summaryWith(const std::string& outcome, std::optional<double> progress) {
  EpisodeSummary s;
  s.outcome = outcome;
  if (progress) {
    s.run.emplace();
    s.run->metrics.progress_final = *progress;
  }
  return s;
}

// The tests' metric, fixed whichever coverageMetric() the reports use.
const ContinuousMetric kProgress = {"progress_final",
                                    [](const EpisodeMetrics& m) { return m.progress_final; }};

TEST(ExperimentSupport, CoverageMetricReadsTheRunAndIsNaNWithoutOne) {
  const ContinuousMetric cov = coverageMetric();
  const EpisodeSummary ran = summaryWith("success", 0.8);
  EXPECT_GT(std::string(cov.name).size(), 0u);
  EXPECT_DOUBLE_EQ(cov.value(ran), cov.of(ran.run->metrics));
  EXPECT_TRUE(std::isnan(cov.value(summaryWith(kCrashedLabel, std::nullopt))));
  const ContinuousMetric& m = kProgress;
  EXPECT_DOUBLE_EQ(m.value(ran), 0.8);
  const std::vector<EpisodeSummary> s = {summaryWith("success", 0.8),
                                         summaryWith(kCrashedLabel, std::nullopt),
                                         summaryWith("stopped_short", 0.6)};
  const std::vector<double> v = metricValuesIf(s, m, [](std::size_t) { return true; });
  ASSERT_EQ(v.size(), 2u);  // the crash has no metric
  EXPECT_DOUBLE_EQ(v[1], 0.6);
  EXPECT_EQ(defaultCoverageThresholds().front(), 0.5);
  EXPECT_EQ(defaultCoverageThresholds().back(), 1.0);
}

TEST(ExperimentSupport, ComparePairsKeepsCrashesInMcNemarOnly) {
  // A: success, success, crash; B: stopped_short, success, success
  const std::vector<EpisodeSummary> s = {summaryWith("success", 0.80),
                                         summaryWith("success", 0.82),
                                         summaryWith(kCrashedLabel, std::nullopt),
                                         summaryWith("stopped_short", 0.70),
                                         summaryWith("success", 0.80),
                                         summaryWith("success", 0.81)};
  const PairedComparison c = comparePairs(s, {{0, 3}, {1, 4}, {2, 5}}, kProgress);
  EXPECT_EQ(c.mcnemar.n, 3u);
  EXPECT_EQ(c.mcnemar.only_a, 1u);
  EXPECT_EQ(c.mcnemar.only_b, 1u);
  EXPECT_EQ(c.mcnemar.both, 1u);
  EXPECT_EQ(c.wilcoxon.n, 2u);  // the crash's pair has no metric
  EXPECT_NEAR(c.mean_difference.mean, (0.10 + 0.02) / 2.0, 1e-12);
  const nlohmann::json j = pairedComparisonJson(c);
  EXPECT_EQ(j["pairs"], 3);
  EXPECT_EQ(j["wilcoxon"]["pairs"], 2);
  EXPECT_EQ(pairedComparisonCells(c).size(), pairedComparisonHeader("A", "B").size());
}

TEST(ExperimentSupport, StatisticsText) {
  EXPECT_EQ(meanIntervalText(meanWithTInterval({1, 2, 3, 4, 5}), 2), "3.00 [1.04, 4.96]");
  EXPECT_EQ(meanIntervalText(meanWithTInterval({0.5}), 2), "0.50");
  EXPECT_EQ(meanIntervalText(meanWithTInterval({})), "-");
  EXPECT_EQ(pValueText(0.0390625), "0.039");
  EXPECT_EQ(pValueText(1e-5), "< 0.001");
  const std::string t = thresholdTable("m", {"A"}, {rateVsThreshold({0.4, 0.6, 0.9}, {0.5, 1.0})});
  EXPECT_NE(t.find("| 0.50 | 2/3, 67%"), std::string::npos) << t;
  EXPECT_NE(t.find("| 1.00 | 0/3, 0%"), std::string::npos) << t;
}

TEST(ExperimentSupport, OnlyAQuickRunSaysItIsASmokeTest) {
  ExperimentOptions o;
  o.out = "x";
  EXPECT_EQ(quickNotice(o), "");
  o.quick = true;
  EXPECT_NE(quickNotice(o).find("SMOKE TEST (--quick)"), std::string::npos);
  EXPECT_NE(quickNotice(o).find("not the full run's"), std::string::npos);
}

}  // namespace
}  // namespace armscye
