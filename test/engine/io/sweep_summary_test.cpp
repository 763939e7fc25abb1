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
