// The typed episode summary and its JSON result line: exact text, round trips, the same metrics
// as results.json, and errors that name the bad key.
#include "engine/episode/episode_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "engine/batch/job_labels.hpp"
#include "engine/episode/episode_report.hpp"
#include "engine/io/csv_table.hpp"

namespace armscye {
namespace {

EpisodeResult knownResult() {
  EpisodeResult r;
  r.outcome = Outcome::stuck_at_elbow;
  r.detail = "ring stopped at s 0.41";
  r.events = {{1.0, "dressing_start", "go", 0.0, ""}, {3.5, "elbow_passage", "", 2.0, "deg"}};
  EpisodeMetrics& m = r.metrics;
  m.progress_final = 0.5;
  m.progress_min_final = 0.25;
  m.progress_max = 0.75;
  m.winding_final = 1.0;
  m.psi_initial_deg = 90.0;
  m.psi_final_deg = 95.5;
  m.estimator_error_max_m = 0.03125;
  m.estimator_error_avg_m = 0.015625;
  m.peak_pull_N = 4.5;
  m.grasp_lag_max_m = 0.0078125;
  m.peak_force_on_arm_N = 2.25;
  m.min_clearance_m = 0.0625;
  m.path_length_m = 0.875;
  m.policy_progress_final = 0.625;
  m.encircles_final = true;
  m.upper_arm_ratio_final = 0.75;
  m.whole_arm_ratio_final = 0.875;
  m.seam_gap_final_m = 0.0625;
  m.ring_speed_final_mps = 0.001;
  m.after_converged[0] = {10.0, true, 0.5, 0.75, 0.125, 0.03125, -1.0};
  m.after_converged[1] = {11.0, true, 0.75, 0.875, 0.0625, 0.001, -1.0};
  m.time_to_rest_s = 1.5;
  m.time_to_converge_s = 7.25;
  m.penetration_max_m = 0.002;
  m.penetration_p99_m = 0.001;
  m.gripper_path_end_gap_m = 0.015625;
  m.path_end_shift_m = 0.046875;
  m.pull_time_above_s = 0.25;
  m.peak_wrist_force_N = 7.5;
  m.wrist_force_time_above_s = 0.125;
  m.peak_shoulder_torque_Nm = 3.25;
  m.shoulder_torque_time_above_s = 0.5;
  m.peak_elbow_torque_Nm = 1.75;
  m.elbow_torque_time_above_s = 0.0625;
  m.sim_time_s = 12.0;
  m.wall_time_s = 3.5;
  m.cloth_steps = 48000;
  r.state_hash = 0x00ab12cd34ef5678ULL;
  return r;
}

EpisodeSummary knownSummary() {
  return summarizeEpisode("psi90_inner", {{"psi_deg", 90.0}, {"strategy", "inner"}}, knownResult(),
                          0.375, 0.5);
}

TEST(EpisodeSummary, KnownSummaryGivesTheExactLine) {
  const std::string expected =
      R"({"detail":"ring stopped at s 0.41","events":["dressing_start","elbow_passage"],)"
      R"("metrics":{"after_converged":[{"after_s":0.0,"encircles":true,"ring_speed_mps":0.03125,)"
      R"("seam_gap_m":0.125,"t_s":10.0,"upper_arm_ratio":0.5,"whole_arm_ratio":0.75,)"
      R"("winding":-1.0},{"after_s":1.0,"encircles":true,"ring_speed_mps":0.001,)"
      R"("seam_gap_m":0.0625,"t_s":11.0,"upper_arm_ratio":0.75,"whole_arm_ratio":0.875,)"
      R"("winding":-1.0}],"cloth_steps":48000,"elbow_torque_time_above_s":0.0625,)"
      R"("encircles_final":true,)"
      R"("estimator_error_avg_m":0.015625,"estimator_error_max_m":0.03125,"gate_wait_s":null,)"
      R"("grasp_lag_max_m":0.0078125,)"
      R"("gripper_path_end_gap_m":0.015625,"min_clearance_m":0.0625,"not_at_rest":false,)"
      R"("path_end_shift_m":0.046875,"path_length_m":0.875,"peak_elbow_torque_Nm":1.75,)"
      R"("peak_force_on_arm_N":2.25,"peak_pull_N":4.5,"peak_shoulder_torque_Nm":3.25,)"
      R"("peak_wrist_force_N":7.5,)"
      R"("penetration_max_m":0.002,"penetration_p99_m":0.001,"policy_progress_final":0.625,)"
      R"("progress_final":0.5,"progress_max":0.75,"progress_min_final":0.25,)"
      R"("psi_at_elbow_passage_deg":null,"psi_final_deg":95.5,"psi_initial_deg":90.0,)"
      R"("pull_time_above_s":0.25,)"
      R"("ring_speed_final_mps":0.001,"seam_gap_final_m":0.0625,)"
      R"("shoulder_torque_time_above_s":0.5,"sim_time_s":12.0,)"
      R"("time_to_converge_s":7.25,"time_to_rest_s":1.5,"upper_arm_ratio_final":0.75,"whole_arm_ratio_final":0.875,)"
      R"("winding_final":1.0,"wrist_force_time_above_s":0.125},)"
      R"("name":"psi90_inner","outcome":"stuck_at_elbow",)"
      R"("params":{"psi_deg":90.0,"strategy":"inner"},"s_elbow_begin":0.375,"s_elbow_end":0.5,)"
      R"("state_hash":"00ab12cd34ef5678","wall_time_s":3.5})";
  EXPECT_EQ(toJson(knownSummary()).dump(), expected);
}

TEST(EpisodeSummary, LineCarriesTheMetricsOfResultsJson) {
  // Oracle: the line's metrics are the episode's results.json metrics (written elsewhere), its
  // state hash the same text, and its wall time the metrics' one.
  const EpisodeResult r = knownResult();
  const nlohmann::json full = episodeResultsJson(Scenario{}, r);
  const nlohmann::json line = toJson(knownSummary());
  EXPECT_EQ(line["metrics"], full["metrics"]);
  EXPECT_EQ(line["state_hash"], full["state_hash"]);
  EXPECT_EQ(line["wall_time_s"], full["wall_time_s"]);
}

TEST(EpisodeSummary, RoundTripIsExact) {
  EpisodeSummary s = knownSummary();
  s.run->metrics.peak_pull_N = 0.1 + 0.2;  // not a short decimal
  s.run->metrics.min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  const nlohmann::json j = toJson(s);
  const EpisodeSummary back = episodeSummaryFromJson(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(toJson(back).dump(), j.dump());
  EXPECT_EQ(back.name, s.name);
  EXPECT_EQ(back.outcome, s.outcome);
  ASSERT_TRUE(back.run.has_value());
  EXPECT_EQ(back.run->state_hash, s.run->state_hash);
  EXPECT_EQ(back.metrics().peak_pull_N, 0.1 + 0.2);
  EXPECT_TRUE(std::isnan(back.metrics().min_clearance_m));  // written as null
  // a missing measurement stays missing (null), a present one keeps its value
  EXPECT_FALSE(back.metrics().psi_at_elbow_passage_deg.has_value());
  EXPECT_EQ(back.metrics().time_to_rest_s, std::optional<double>(1.5));
  EXPECT_EQ(back.metrics().time_to_converge_s, std::optional<double>(7.25));
  EXPECT_FALSE(back.metrics().gate_wait_s.has_value());
  EXPECT_EQ(back.metrics().wall_time_s, 3.5);
  EXPECT_EQ(back.metrics().cloth_steps, 48000);
  EXPECT_EQ(back.run->events, s.run->events);
  EXPECT_EQ(back.run->s_elbow_begin, 0.375);
  // the coverage snapshots reached come back in their places, the others stay unreached
  EXPECT_EQ(back.metrics().after_converged[1].seam_gap_m, 0.0625);
  EXPECT_TRUE(back.metrics().after_converged[1].encircles);
  EXPECT_EQ(back.metrics().after_converged[2].t_s, -1.0);
  EXPECT_TRUE(back.metrics().encircles_final);
  EXPECT_FALSE(back.metrics().not_at_rest);
}

TEST(EpisodeSummary, FailedEpisodeHasOnlyItsLabel) {
  const EpisodeSummary s{"bad", {{"k", 1}}, job_label::kSetupFailure, "no mesh", {}};
  const nlohmann::json j = toJson(s);
  EXPECT_EQ(j.dump(),
            R"({"detail":"no mesh","name":"bad","outcome":"setup_failure","params":{"k":1}})");
  const EpisodeSummary back = episodeSummaryFromJson(j);
  EXPECT_FALSE(back.run.has_value());
  EXPECT_EQ(back.params, s.params);
  EXPECT_THROW(back.metrics(), std::logic_error);
}

// The InputError message of reading `line`, or "" when it reads.
std::string readError(const nlohmann::json& line) {
  try {
    episodeSummaryFromJson(line);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeSummary, BadLinesNameTheKey) {
  const nlohmann::json good = toJson(knownSummary());
  EXPECT_EQ(readError(good), "");
  nlohmann::json j = good;
  j.erase("outcome");
  EXPECT_NE(readError(j).find("outcome"), std::string::npos) << readError(j);
  j = good;
  j["metrics"]["peak_pull_N"] = "high";
  EXPECT_NE(readError(j).find("metrics.peak_pull_N: expected a number"), std::string::npos)
      << readError(j);
  j = good;
  j["metrics"].erase("cloth_steps");
  EXPECT_NE(readError(j).find("metrics.cloth_steps"), std::string::npos) << readError(j);
  j = good;
  j["state_hash"] = "xyz";
  EXPECT_NE(readError(j).find("state_hash"), std::string::npos) << readError(j);
  j = good;
  j["events"] = {1, 2};
  EXPECT_NE(readError(j).find("events"), std::string::npos) << readError(j);
  j = good;
  j.erase("wall_time_s");
  EXPECT_NE(readError(j).find("wall_time_s"), std::string::npos) << readError(j);
  j = good;
  j["metrics"]["not_at_rest"] = 1;
  EXPECT_NE(readError(j).find("metrics.not_at_rest: expected true or false"), std::string::npos)
      << readError(j);
  j = good;
  j["metrics"]["after_converged"][0]["after_s"] = 3.0;
  EXPECT_NE(readError(j).find("metrics.after_converged[].after_s"), std::string::npos)
      << readError(j);
  j = good;
  j["metrics"]["after_converged"][1].erase("seam_gap_m");
  EXPECT_NE(readError(j).find("metrics.after_converged[].seam_gap_m"), std::string::npos)
      << readError(j);
  EXPECT_NE(readError(nlohmann::json::array()).find("object"), std::string::npos);
}

TEST(EpisodeSummary, SafetyMetricsRoundTrip) {
  // Oracle: knownResult's safety values, each read back into its own field.
  const EpisodeSummary back =
      episodeSummaryFromJson(nlohmann::json::parse(toJson(knownSummary()).dump()));
  const EpisodeMetrics& m = back.metrics();
  EXPECT_EQ(m.pull_time_above_s, 0.25);
  EXPECT_EQ(m.peak_wrist_force_N, 7.5);
  EXPECT_EQ(m.wrist_force_time_above_s, 0.125);
  EXPECT_EQ(m.peak_shoulder_torque_Nm, 3.25);
  EXPECT_EQ(m.shoulder_torque_time_above_s, 0.5);
  EXPECT_EQ(m.peak_elbow_torque_Nm, 1.75);
  EXPECT_EQ(m.elbow_torque_time_above_s, 0.0625);
  // a line without them (written before they existed) names the missing key
  nlohmann::json j = toJson(knownSummary());
  j["metrics"].erase("peak_wrist_force_N");
  EXPECT_NE(readError(j).find("metrics.peak_wrist_force_N: expected a value"), std::string::npos)
      << readError(j);
}

}  // namespace
}  // namespace armscye
