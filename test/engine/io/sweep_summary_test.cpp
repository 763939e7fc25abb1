// Sweep summaries: Wilson intervals against published values, per-axis and per-pair tables.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/io/sweep_summary.hpp"

namespace armscye {
namespace {

using nlohmann::json;

TEST(SweepSummary, WilsonIntervalMatchesReferenceValues) {
  // Reference values of the Wilson (1927) score interval at z = 1.96 (Newcombe 1998).
  WilsonInterval w = wilsonInterval(5, 10);
  EXPECT_NEAR(w.low, 0.2366, 1e-4);
  EXPECT_NEAR(w.high, 0.7634, 1e-4);
  w = wilsonInterval(0, 10);
  EXPECT_NEAR(w.low, 0.0, 1e-12);
  EXPECT_NEAR(w.high, 0.2775, 1e-4);
  w = wilsonInterval(10, 10);
  EXPECT_NEAR(w.low, 0.7225, 1e-4);
  EXPECT_NEAR(w.high, 1.0, 1e-12);
  w = wilsonInterval(81, 263);
  EXPECT_NEAR(w.low, 0.2553, 1e-3);
  EXPECT_NEAR(w.high, 0.3662, 1e-3);
  w = wilsonInterval(0, 0);
  EXPECT_EQ(w.low, 0.0);
  EXPECT_EQ(w.high, 1.0);
}

json result(const std::string& a, const std::string& b, const std::string& label) {
  return {{"job_id", a + b + label}, {"label", label}, {"params", {{"a", a}, {"b", b}}}};
}

TEST(SweepSummary, TablesPerAxisAndPair) {
  std::vector<json> rs;
  rs.reserve(7);
  for (int i = 0; i < 3; ++i)
    rs.push_back(result("1", "x", "success"));
  rs.push_back(result("1", "y", "slip"));
  rs.push_back(result("2", "x", "success"));
  rs.push_back(result("2", "y", "crashed"));
  rs.push_back(result("2", "y", "slip"));
  const std::vector<SweepAxis> axes = {{"a", {"2", "1"}, -1}, {"b", {"x", "y"}, -1}};
  const SweepSummary s = summarizeResults(rs, axes);
  EXPECT_EQ(s.labels, (std::vector<std::string>{"success", "crashed", "slip"}));
  EXPECT_EQ(s.overall.n, 7u);
  EXPECT_EQ(s.overall.successes, 4u);
  ASSERT_EQ(s.per_axis.size(), 2u);
  ASSERT_EQ(s.per_axis[0].cells.size(), 2u);
  EXPECT_EQ(s.per_axis[0].cells[0].values[0], "2");  // the spec's value order
  EXPECT_EQ(s.per_axis[0].cells[0].n, 3u);
  EXPECT_EQ(s.per_axis[0].cells[0].successes, 1u);
  EXPECT_EQ(s.per_axis[0].cells[1].n, 4u);
  EXPECT_EQ(s.per_axis[0].cells[1].successes, 3u);
  ASSERT_EQ(s.per_pair.size(), 1u);
  ASSERT_EQ(s.per_pair[0].cells.size(), 4u);
  const SummaryCell& c = s.per_pair[0].cells[1];  // a=2, b=y
  EXPECT_EQ(c.values, (std::vector<std::string>{"2", "y"}));
  EXPECT_EQ(c.n, 2u);
  EXPECT_EQ(c.labels.at("crashed"), 1u);
  EXPECT_EQ(c.labels.at("slip"), 1u);

  // Zipped axes get no pair table.
  const std::vector<SweepAxis> zipped = {{"a", {}, 0}, {"b", {}, 0}};
  EXPECT_TRUE(summarizeResults(rs, zipped).per_pair.empty());

  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "sweep_summary";
  std::filesystem::remove_all(dir);
  const auto files = writeSummaryCsv(s, dir);
  EXPECT_EQ(files.size(), 2u + 2u + 1u);
  std::ifstream in(dir / "axis_a.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "a,n,successes,success_rate,wilson95_low,wilson95_high,success,crashed,slip\n"
            "2,3,1,0.333333,0.0614919,0.79234,1,1,1\n"
            "1,4,3,0.75,0.300642,0.954413,3,0,1\n");
  std::ifstream f(dir / "failures.csv");
  std::stringstream ft;
  ft << f.rdbuf();
  EXPECT_NE(ft.str().find("slip,2,0.666667,0.285714"), std::string::npos) << ft.str();
}

}  // namespace
}  // namespace armscye

namespace armscye {
namespace {

TEST(SweepSummary, ParamsAreTypedAsYamlReadsThem) {
  EXPECT_TRUE(typedParamValue("60").is_number_integer());
  EXPECT_EQ(typedParamValue("60").get<int>(), 60);
  EXPECT_TRUE(typedParamValue("0.25").is_number_float());
  EXPECT_EQ(typedParamValue("0.25").get<double>(), 0.25);
  EXPECT_EQ(typedParamValue("true"), json(true));
  EXPECT_EQ(typedParamValue("false"), json(false));
  EXPECT_EQ(typedParamValue("long_soft_sleeve"), json("long_soft_sleeve"));
  EXPECT_EQ(typedParamValue("nan"), json("nan"));  // not a finite number: kept as text
  EXPECT_EQ(typedParamValue("1e999"), json("1e999"));
  EXPECT_EQ(typedParamValue(""), json(""));
  // Typed and text-valued lines of the same value land in the same cell.
  std::vector<json> rs = {{{"label", "success"}, {"params", {{"a", 60}}}},
                          {{"label", "slip"}, {"params", {{"a", "60"}}}}};
  const SweepSummary s = summarizeResults(rs, {{"a", {"60"}, -1}});
  ASSERT_EQ(s.per_axis[0].cells.size(), 1u);
  EXPECT_EQ(s.per_axis[0].cells[0].n, 2u);
}

TEST(SweepSummary, JobsCsvIsOneFlatRowPerJob) {
  std::vector<json> rs = {
      {{"job_id", "j1"},
       {"seed", 1},
       {"label", "success"},
       {"exit_code", 0},
       {"params", {{"posture.elbow_angle_deg", 90}, {"garment.preset", "long_rigid_sleeve"}}},
       {"metrics",
        {{"progress_final", 0.5}, {"not_at_rest", false}, {"after_converged", json::array()}}},
       {"episode_wall_time_s", 1.25},
       {"process_wall_time_s", 1.5}},
      {{"job_id", "j2"},
       {"seed", 2},
       {"label", "crashed"},
       {"signal", 9},
       {"params", {{"posture.elbow_angle_deg", "120"}, {"garment.preset", "a,b"}}}}};
  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "sweep_jobs_csv";
  std::filesystem::remove_all(dir);
  const auto path = writeJobsCsv(rs, dir / "jobs.csv");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "job_id,seed,label,exit_code,signal,episode_wall_time_s,process_wall_time_s,"
            "garment.preset,posture.elbow_angle_deg,not_at_rest,progress_final\n"
            "j1,1,success,0,,1.25,1.5,long_rigid_sleeve,90,false,0.5\n"
            "j2,2,crashed,,9,,,\"a,b\",120,,\n");
}

}  // namespace
}  // namespace armscye
