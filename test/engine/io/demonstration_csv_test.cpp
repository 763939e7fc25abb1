#include "engine/io/demonstration_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/io/csv_table.hpp"
#include "test/controllers/synthetic_demos.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

fs::path tmpDir() {
  fs::path d = fs::path(ARMSCYE_BINARY_DIR) / "io_demonstration_csv_test";
  fs::create_directories(d);
  return d;
}

const std::string kHeader =
    "t,x,y,z,qx,qy,qz,qw,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y,"
    "hand_z\n";
const std::string kPosture = ",0,0,0,0.25,0,0,0.25,0.26,0\n";

std::string file(const std::string& name, const std::string& body) {
  std::string p = (tmpDir() / name).string();
  std::ofstream(p) << kHeader << body;
  return p;
}

void expectError(const std::string& path, const std::string& needle) {
  try {
    readDemonstrationCsv(path);
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(DemonstrationCsv, ReadsTheShippedDemonstrations) {
  const auto demos = readDemonstrationDir(std::string(ARMSCYE_SOURCE_DIR) + "/test/data/demos");
  ASSERT_EQ(demos.size(), 4u);
  EXPECT_EQ(demos[0].name, "psi110.csv");  // sorted by name
  for (const Demonstration& d : demos) {
    EXPECT_EQ(d.t.size(), 60u);
    EXPECT_NEAR(upperArmLength(d.posture), 0.253, 1e-9);
    EXPECT_NEAR(d.q.back().norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(elbowAngle(demos[3].posture), M_PI / 2, 1e-9);  // psi90.csv
}

TEST(DemonstrationCsv, RoundTrip) {
  const Demonstration d = testing::syntheticDemo(2.0, 20);
  const std::string p = (tmpDir() / "rt.csv").string();
  writeDemonstrationCsv(p, d);
  const Demonstration r = readDemonstrationCsv(p);
  EXPECT_EQ(r.name, "rt.csv");
  ASSERT_EQ(r.t.size(), 20u);
  EXPECT_EQ(r.x[7], d.x[7]);
  EXPECT_EQ(r.t[19], d.t[19]);
  EXPECT_LT(r.q[5].angularDistance(d.q[5]), 1e-12);
  EXPECT_EQ(r.posture.p_h, d.posture.p_h);
}

TEST(DemonstrationCsv, ErrorsNameFileLineAndColumn) {
  const std::string row0 = "0,0.3,0.2,-0.1,0,0,0,1" + kPosture;
  expectError(file("time.csv", row0 + "0,0.3,0.2,-0.1,0,0,0,1" + kPosture), ":3: column 't'");
  expectError(file("quat.csv", row0 + "1,0.3,0.2,-0.1,0,0,0,0" + kPosture), ":3: columns 'qx");
  expectError(file("nan.csv", row0 + "1,0.3,abc,-0.1,0,0,0,1" + kPosture), "column 'y'");
  expectError(file("short.csv", row0), "at least 2 rows");
  expectError(file("arm.csv",
                   "0,0.3,0.2,-0.1,0,0,0,1,0,0,0,0,0,0,1,1,1\n1,0,0,0,0,0,0,1,0,0,0,0,0,0,1,1,1\n"),
              "elbow");
  {
    const std::string p = (tmpDir() / "cols.csv").string();
    std::ofstream(p) << "t,x,y,z\n0,0,0,0\n1,0,0,0\n";
    expectError(p, "missing column");
  }
  EXPECT_THROW(readDemonstrationDir((tmpDir() / "nope").string()), InputError);
  fs::create_directories(tmpDir() / "empty");
  EXPECT_THROW(readDemonstrationDir((tmpDir() / "empty").string()), InputError);
}

}  // namespace
}  // namespace armscye
