// What an episode writes: the time series carries the true skeleton and the force vectors (an
// F/T sensor's reading) beside the magnitudes, and reads as a posture file; an event's value is
// in the unit it names.
#include "engine/episode/episode_report.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/io/csv_table.hpp"
#include "engine/io/posture_csv.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

EpisodeResult oneSampleResult() {
  EpisodeResult r;
  EpisodeSample s;
  s.t = 0.01;
  s.W_p_shoulder = {0.0, 0.0, 1.0};
  s.W_p_elbow = {0.25, 0.0, 1.0};
  s.W_p_hand = {0.25, 0.26, 1.0};
  s.W_f_pull = {0.5, -1.5, 2.0};
  s.pull = 1.2;  // the slip monitor's filtered magnitude: not |W_f_pull|
  s.W_f_arm = {3.0, 0.0, -4.0};
  s.force_on_arm = 5.0;
  s.wrist_force_N = 6.5;
  s.shoulder_torque_Nm = 2.5;
  s.elbow_torque_Nm = 1.25;
  r.samples = {s, s};
  r.samples[1].t = 0.02;
  r.events.push_back(
      {0.02, "elbow_passage", "ring centroid at the elbow, psi = 100.0 deg", 100.0, "deg"});
  return r;
}

TEST(EpisodeReport, TimeSeriesHasTheSkeletonAndTheForceVectors) {
  const fs::path dir = fs::temp_directory_path() / "armscye_episode_report_test";
  fs::remove_all(dir);
  const EpisodeResult r = oneSampleResult();
  writeEpisodeOutputs(dir.string(), Scenario{}, r, nullptr);
  const CsvTable t = readCsv((dir / "timeseries.csv").string());
  ASSERT_EQ(t.rows.size(), 2u);
  const auto at = [&](const char* column) {
    return t.rows[0][static_cast<std::size_t>(t.requireColumn(column))];
  };
  EXPECT_EQ(at("shoulder_z_m"), 1.0);
  EXPECT_EQ(at("hand_y_m"), 0.26);
  EXPECT_EQ(at("pull_x_N"), 0.5);
  EXPECT_EQ(at("pull_y_N"), -1.5);
  EXPECT_EQ(at("pull_z_N"), 2.0);
  EXPECT_EQ(at("pull_N"), 1.2);
  EXPECT_EQ(at("force_on_arm_x_N"), 3.0);
  EXPECT_EQ(at("force_on_arm_z_N"), -4.0);
  EXPECT_EQ(at("force_on_arm_N"), 5.0);
  EXPECT_EQ(at("wrist_force_N"), 6.5);
  EXPECT_EQ(at("shoulder_torque_Nm"), 2.5);
  EXPECT_EQ(at("elbow_torque_Nm"), 1.25);
  // the time series is a posture file: armscye-estimate reads it as it is
  const PostureSequence seq = readPostureCsv((dir / "timeseries.csv").string());
  ASSERT_EQ(seq.postures.size(), 2u);
  EXPECT_EQ(seq.t[1], 0.02);
  EXPECT_EQ(seq.postures[0].p_h, r.samples[0].W_p_hand);

  std::ifstream in(dir / "results.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["events"].size(), 1u);
  EXPECT_EQ(j["events"][0]["value"], 100.0);
  EXPECT_EQ(j["events"][0]["unit"], "deg");
  // the thresholds the safety metrics' times above were read against
  // (the key table's `safety` section in scenario.keys)
  EXPECT_EQ(j["scenario"]["keys"]["safety"]["pull_N"], SafetyThresholds{}.pull_N);
  EXPECT_EQ(j["scenario"]["keys"]["safety"]["elbow_torque_Nm"], SafetyThresholds{}.elbow_torque_Nm);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armscye
