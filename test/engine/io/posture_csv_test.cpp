#include "engine/io/posture_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace armscye {
namespace {

std::string writeTemp(const std::string& name, const std::string& content) {
  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "posture";
  std::filesystem::create_directories(dir);
  std::string path = (dir / name).string();
  std::ofstream(path) << content;
  return path;
}

constexpr const char* kHeader =
    "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y,hand_z\n";

TEST(PostureCsv, RoundTrip) {
  PostureSequence seq;
  for (int i = 0; i < 3; ++i) {
    ArmPosture p;
    p.p_e = {0.25, 0.01 * i, 0.0};
    p.p_h = {0.25, 0.26, 0.001 * i};
    seq.t.push_back(0.01 * i);
    seq.postures.push_back(p);
  }
  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "posture";
  const std::string path = (dir / "rt.csv").string();
  writePostureCsv(path, seq);
  const PostureSequence back = readPostureCsv(path);
  ASSERT_EQ(back.postures.size(), 3u);
  EXPECT_EQ(back.postures[2].p_e, seq.postures[2].p_e);
  EXPECT_EQ(back.t[1], seq.t[1]);
}

TEST(PostureCsv, ZeroLengthSegmentNamesLineAndColumns) {
  const auto p = writeTemp("zero.csv", std::string(kHeader) + "0,0,0,0,0.25,0,0,0.5,0,0\n" +
                                           "0.1,0,0,0,0.25,0,0,0.25,0,0\n");
  try {
    readPostureCsv(p);
    FAIL() << "accepted a zero-length forearm";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              p + ":3: columns 'hand_*': zero-length forearm (hand equals elbow)");
  }
}

TEST(PostureCsv, MissingColumnAndNoRows) {
  const auto p = writeTemp("nohand.csv", "t,shoulder_x,shoulder_y,shoulder_z\n0,0,0,0\n");
  EXPECT_THROW(readPostureCsv(p), InputError);
  const auto q = writeTemp("norows.csv", kHeader);
  EXPECT_THROW(readPostureCsv(q), InputError);
}

// The episode's time series names its units (t_s, shoulder_x_m, ...) and has more columns: it
// reads as a posture file.
TEST(PostureCsv, ReadsTheUnitSuffixedColumnsOfATimeSeries) {
  const auto p = writeTemp(
      "timeseries.csv",
      "t_s,pull_N,shoulder_x_m,shoulder_y_m,shoulder_z_m,elbow_x_m,elbow_y_m,elbow_z_m,hand_x_m,"
      "hand_y_m,hand_z_m\n0,1.5,0,0,1,0.25,0,1,0.25,0.26,1\n0.01,1.6,0,0,1,0.25,0.01,1,0.25,0.27,"
      "1\n");
  const PostureSequence seq = readPostureCsv(p);
  ASSERT_EQ(seq.postures.size(), 2u);
  EXPECT_EQ(seq.t[1], 0.01);
  EXPECT_EQ(seq.postures[1].p_e, Eigen::Vector3d(0.25, 0.01, 1.0));
  EXPECT_EQ(seq.postures[1].p_h, Eigen::Vector3d(0.25, 0.27, 1.0));
}

}  // namespace
}  // namespace armscye
