// armscye-gmm and armscye-train end to end, as a user runs them.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "engine/io/csv_table.hpp"
#include "engine/io/model_json.hpp"
#include "test/tools/tool_runner.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;
using test::runTool;

// Two well-separated 2-D clusters plus a dependent third column.
std::string clusterData() {
  const fs::path p = test::toolTmpDir("gmm") / "data.csv";
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 400; ++i) {
    const double cx = i % 2 ? 1.0 : -1.0;
    const double a = cx + n(rng);
    const double b = 0.5 * cx + n(rng);
    rows.push_back({a, b, 2.0 * a + 0.1 * n(rng)});
  }
  writeCsvAtomic(p.string(), {"a", "b", "c"}, rows);
  return p.string();
}

TEST(ArmscyeGmm, BicPicksTwoClustersAndPredictConditions) {
  const std::string data = clusterData();
  const fs::path model = test::toolTmpDir("gmm") / "model.json";
  auto r = runTool("armscye-gmm fit --data " + data +
                   " --columns a,b,c --k-min 1 --k-max 5 --seed 3"
                   " --out " +
                   model.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("BIC"), std::string::npos);
  const NamedGmm m = readGmmJson(model.string());
  EXPECT_EQ(m.gmm.weights.size(), 2);
  EXPECT_EQ(m.columns, (std::vector<std::string>{"a", "b", "c"}));

  const fs::path query = test::toolTmpDir("gmm") / "query.csv";
  writeCsvAtomic(query.string(), {"a"}, {{-1.0}, {1.0}});
  const fs::path out = test::toolTmpDir("gmm") / "pred.csv";
  r = runTool("armscye-gmm predict --model " + model.string() + " --inputs a --data " +
              query.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const CsvTable t =
      readCsv(out.string(), {"a", "mean_b", "mean_c", "cov_b_b", "cov_b_c", "cov_c_b", "cov_c_c"});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_NEAR(t.rows[0][t.requireColumn("mean_b")], -0.5, 0.05);
  EXPECT_NEAR(t.rows[1][t.requireColumn("mean_c")], 2.0, 0.05);
  EXPECT_GT(t.rows[0][t.requireColumn("cov_b_b")], 0.0);
}

TEST(ArmscyeGmm, BadInputExitsTwo) {
  const fs::path bad = test::toolTmpDir("gmm") / "bad.csv";
  std::ofstream(bad) << "a,b\n1,2\n3,x\n";
  const fs::path out = test::toolTmpDir("gmm") / "bad.json";
  fs::remove(out);
  const auto r = runTool("armscye-gmm fit --data " + bad.string() + " --columns a,b --k 1 --out " +
                         out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string() + ":3: column 'b'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  const fs::path notjson = test::toolTmpDir("gmm") / "not.json";
  std::ofstream(notjson) << "{\"format_version\": 99}";
  const auto r2 = runTool("armscye-gmm predict --model " + notjson.string() +
                          " --inputs a --data " + bad.string() + " --out " + out.string());
  EXPECT_EQ(r2.status, 2) << r2.output;
}

TEST(ArmscyeTrain, TrainsBothPoliciesFromDemonstrations) {
  const std::string demos = std::string(ARMSCYE_SOURCE_DIR) + "/test/data/demos";
  for (const std::string policy : {"dressing-coordinate", "tpgmm"}) {
    const fs::path out = test::toolTmpDir("train") / (policy + ".json");
    const auto r = runTool("armscye-train --demos " + demos + " --policy " + policy + " --out " +
                           out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("reconstruction error"), std::string::npos) << r.output;
    EXPECT_NE(loadPolicy(out.string()), nullptr);
  }
  const auto bad = runTool("armscye-train --demos " + demos + " --policy nonsense --out x.json");
  EXPECT_EQ(bad.status, 2);
}

}  // namespace
}  // namespace armscye
