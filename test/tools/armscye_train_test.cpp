// armscye-train on the shipped demonstrations: a BIC choice on the edge of the search (K =
// --k-max with BIC still falling) is a warning in the report and on stderr; with room to widen,
// the search goes past --k-max and says so.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test/tools/tool_runner.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

using test::runTool;
using test::ToolRun;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string trainCmd(const fs::path& out, const std::string& extra) {
  return "armscye-train --demos " + std::string(ARMSCYE_SOURCE_DIR) +
         "/assets/demos --policy dressing-coordinate --no-dz --k-max 2 --out " + out.string() +
         " " + extra;
}

TEST(ArmscyeTrain, ABicChoiceOnTheSearchEdgeIsAWarningInTheReport) {
  const fs::path dir = test::toolTmpDir("train_edge");
  // Eight demonstrations need more than two components: BIC still falls at K = 2.
  const ToolRun r = runTool(trainCmd(dir / "edge.json", "--k-limit 0"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string report = readText(dir / "edge.json.report.txt");
  EXPECT_NE(report.find("delta_l: K chosen by BIC = 2"), std::string::npos) << report;
  EXPECT_NE(report.find("WARNING: delta_l: BIC is lowest at the search edge K = 2"),
            std::string::npos)
      << report;
  EXPECT_NE(r.output.find("armscye-train: warning: delta_l: BIC is lowest at the search edge"),
            std::string::npos)
      << r.output;
}

TEST(ArmscyeTrain, TheSearchWidensPastKMaxWhileBicFalls) {
  const fs::path dir = test::toolTmpDir("train_widen");
  const ToolRun r = runTool(trainCmd(dir / "wide.json", "--k-limit 20"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string report = readText(dir / "wide.json.report.txt");
  // Both GMMs go past K = 2; delta_theta's BIC turns before the limit of 20 (a minimum, no
  // warning; on the shipped demonstrations at 13), so its search stops there.
  const std::size_t theta = report.find("delta_theta: K chosen by BIC = ");
  ASSERT_NE(theta, std::string::npos) << report;
  const std::string l_part = report.substr(0, theta), theta_part = report.substr(theta);
  EXPECT_NE(l_part.find("BIC was still falling at --k-max 2: the search was widened to K = "),
            std::string::npos)
      << report;
  EXPECT_NE(theta_part.find("BIC was still falling at --k-max 2: the search was widened to K = "),
            std::string::npos)
      << report;
  EXPECT_EQ(theta_part.find("WARNING"), std::string::npos) << report;
  EXPECT_EQ(theta_part.find("widened to K = 20\n"), std::string::npos) << report;
  EXPECT_EQ(report.find("K chosen by BIC = 2,"), std::string::npos) << report;
}

TEST(ArmscyeTrain, BadInputExitsTwoWithTheErrorPrefix) {
  const ToolRun r = runTool("armscye-train --demos /nonexistent --policy tpgmm --out x.json");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output.rfind("armscye-train: error: ", 0), 0u) << r.output;
}

}  // namespace
}  // namespace armscye
