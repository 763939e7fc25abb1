// End-to-end checks of armscye-estimate and armscye-coords as a user runs them.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/posture_csv.hpp"
#include "engine/sim/synthetic_stretch.hpp"
#include "test/tools/tool_runner.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

using test::runTool;
using test::ToolRun;

fs::path tmpDir() {
  return test::toolTmpDir("tools");
}

std::string stretchFile() {
  ArmPosture start;
  start.p_e = {0.253, 0.0, 0.0};
  start.p_h = start.p_e + 0.264 * Eigen::Vector3d(-0.17, 0.98, 0.0).normalized();
  const SyntheticStretch s = synthesizeStretch(start, SyntheticStretchConfig{});
  PostureSequence seq{s.t, s.postures};
  std::string path = (tmpDir() / "stretch.csv").string();
  writePostureCsv(path, seq);
  return path;
}

TEST(ArmscyeEstimate, TrainsAndTests) {
  const std::string stretch = stretchFile();
  const std::string out = (tmpDir() / "est.csv").string();
  const ToolRun r =
      runTool("armscye-estimate --train " + stretch + " --test " + stretch + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Q = diag("), std::string::npos);
  double e_max = -1.0, e_avg = -1.0;
  const auto pos = r.output.find("error_max_mm");
  ASSERT_NE(pos, std::string::npos) << r.output;
  ASSERT_EQ(
      std::sscanf(r.output.c_str() + pos, "error_max_mm %lf error_avg_mm %lf", &e_max, &e_avg), 2);
  EXPECT_GE(e_max, e_avg);
  EXPECT_LT(e_max, 100.0);  // the stretch is gentle; a broken estimator is off by decimetres
  const CsvTable t = readCsv(out, {"t", "elbow_x", "elbow_y", "elbow_z", "error_mm"});
  EXPECT_EQ(t.rows.size(), readPostureCsv(stretch).postures.size());
}

TEST(ArmscyeEstimate, MalformedInputExitsTwoAndWritesNothing) {
  const fs::path bad = tmpDir() / "bad.csv";
  std::ofstream(bad) << "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y,"
                        "hand_z\n0,0,0,0,0.25,0,0,0.25,0.26,0\n0.01,0,0,0,0.25,0,0,oops,0.26,0\n";
  const fs::path out = tmpDir() / "bad-out.csv";
  fs::remove(out);
  const ToolRun r = runTool("armscye-estimate --test " + bad.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string() + ":3: column 'hand_x'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  const ToolRun r2 = runTool("armscye-estimate");
  EXPECT_EQ(r2.status, 2);
}

TEST(ArmscyeCoords, ForwardThenInverseReturnsThePoints) {
  const fs::path posture = tmpDir() / "posture.csv";
  std::ofstream(posture) << "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,"
                            "hand_y,hand_z\n0,0,0,0,0.25,0,0,0.2,0.26,0\n";
  const fs::path pts = tmpDir() / "pts.csv";
  std::ofstream(pts) << "x,y,z\n0.2,0.2,0.05\n0.27,0.01,-0.03\n0.1,-0.02,0.06\n";
  const fs::path slt = tmpDir() / "slt.csv";
  const fs::path back = tmpDir() / "back.csv";
  ToolRun r = runTool("armscye-coords --posture " + posture.string() + " --points " + pts.string() +
                      " --out " + slt.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = runTool("armscye-coords --inverse --posture " + posture.string() + " --points " +
              slt.string() + " --out " + back.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const CsvTable a = readCsv(pts.string());
  const CsvTable b = readCsv(back.string(), {"x", "y", "z"});
  const CsvTable c = readCsv(slt.string(), {"s", "l", "theta"});
  ASSERT_EQ(b.rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.rows[i][j], b.rows[i][j], 1e-9);
    }
    EXPECT_GE(c.rows[i][1], 0.0);
  }
  EXPECT_GT(c.rows[2][0], c.rows[1][0]);  // the shoulder-side point has more progress
}

}  // namespace
}  // namespace armscye
