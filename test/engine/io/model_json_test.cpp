#include "engine/io/model_json.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/io/csv_table.hpp"
#include "test/controllers/synthetic_demos.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

fs::path tmpDir() {
  fs::path d = fs::path(ARMSCYE_BINARY_DIR) / "io_model_json_test";
  fs::create_directories(d);
  return d;
}

std::string writeText(const std::string& name, const std::string& text) {
  std::string p = (tmpDir() / name).string();
  std::ofstream(p) << text;
  return p;
}

NamedGmm exampleGmm() {
  NamedGmm m;
  m.columns = {"a", "b"};
  m.gmm.weights = Eigen::Vector2d(0.25, 0.75);
  m.gmm.means.resize(2, 2);
  m.gmm.means << 0.1, -0.2, 1.0 / 3.0, 2.0;
  Eigen::Matrix2d c0, c1;
  c0 << 0.5, 0.1, 0.1, 0.2;
  c1 << 1e-3, -2e-4, -2e-4, 7e-4;
  m.gmm.covariances = {c0, c1};
  return m;
}

void expectInputError(const std::string& path, const std::string& needle) {
  try {
    readGmmJson(path);
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(ModelJson, GmmRoundTripIsExact) {
  const std::string p = (tmpDir() / "gmm.json").string();
  const NamedGmm m = exampleGmm();
  writeGmmJson(p, m);
  const NamedGmm r = readGmmJson(p);
  EXPECT_EQ(r.columns, m.columns);
  EXPECT_EQ(r.gmm.weights, m.gmm.weights);
  EXPECT_EQ(r.gmm.means, m.gmm.means);
  EXPECT_EQ(r.gmm.covariances[1], m.gmm.covariances[1]);
}

TEST(ModelJson, BadGmmFilesNameTheProblem) {
  const std::string good =
      R"({"format_version": 1, "type": "gmm", "columns": ["a", "b"], "weights": [1.0],
          "means": [[0, 0]], "covariances": [[[1, 0], [0, 1]]]})";
  EXPECT_NO_THROW(readGmmJson(writeText("good.json", good)));
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expectInputError(writeText("v2.json", replace("\"format_version\": 1", "\"format_version\": 2")),
                   "format_version");
  expectInputError(writeText("shape.json", replace("[[0, 0]]", "[[0, 0, 0]]")), "means[0]");
  expectInputError(writeText("k.json", replace("[1.0]", "[0.5, 0.5]")), "means");
  expectInputError(writeText("pd.json", replace("[[1, 0], [0, 1]]", "[[1, 2], [2, 1]]")),
                   "positive definite");
  expectInputError(writeText("missing.json", replace("\"weights\": [1.0],", "")), "weights");
  expectInputError(writeText("type.json", replace("\"gmm\"", "\"policy\"")), "type");
  expectInputError(writeText("str.json", replace("[[0, 0]]", "[[0, \"x\"]]")), "expected a number");
  expectInputError(writeText("syntax.json", "{\"format_version\": 1,"), "not valid JSON");
  expectInputError((tmpDir() / "absent.json").string(), "cannot open");
}

TEST(ModelJson, DressingPolicyRoundTripGivesTheSamePolicy) {
  DressingTrainingConfig c;
  c.k_max = 5;
  const DressingCoordinateModel m =
      trainDressingCoordinatePolicy(testing::syntheticDemos(60), c).model;
  const std::string p = (tmpDir() / "dc.json").string();
  writePolicyJson(p, m);
  std::unique_ptr<DressingPolicy> loaded = loadPolicy(p);
  EXPECT_EQ(loaded->name(), "dressing-coordinate");
  DressingCoordinatePolicy direct(m);
  const Demonstration d = testing::syntheticDemo(2.1, 10);
  PolicyInput in;
  in.posture_estimate = d.posture;
  in.x_gripper = d.x[0];
  direct.reset(in);
  loaded->reset(in);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(direct.step(in).x_target, loaded->step(in).x_target);
  }
}

TEST(ModelJson, TpGmmPolicyRoundTripGivesTheSamePolicy) {
  TpGmmTrainingConfig c;
  c.k_min = 3;
  c.k_max = 4;
  const TpGmmPolicyModel m = trainTpGmmPolicy(testing::syntheticDemos(40), c).model;
  const std::string p = (tmpDir() / "tp.json").string();
  writePolicyJson(p, m);
  std::unique_ptr<DressingPolicy> loaded = loadPolicy(p);
  EXPECT_EQ(loaded->name(), "tpgmm");
  TpGmmPolicy direct(m);
  const ArmPosture posture = testing::planarPosture(2.0);
  EXPECT_EQ(direct.positionAt(posture, 0.4),
            dynamic_cast<TpGmmPolicy&>(*loaded).positionAt(posture, 0.4));
}

TEST(ModelJson, BadPolicyFilesNameTheKey) {
  DressingTrainingConfig c;
  c.k_max = 2;
  c.fit_dz = false;
  const std::string p = (tmpDir() / "dc2.json").string();
  writePolicyJson(p, trainDressingCoordinatePolicy(testing::syntheticDemos(30), c).model);
  std::ifstream in(p);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto expect_error = [&](const std::string& from, const std::string& to,
                          const std::string& needle) {
    std::string s = text;
    const auto pos = s.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    s.replace(pos, from.size(), to);
    try {
      readPolicyJson(writeText("bad_policy.json", s));
      FAIL() << "no error for " << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("\"delta_theta\"\n", "\"delta_x\"\n", "delta_theta");
  expect_error("\"l_max\"", "\"l_maximum\"", "parameters.l_max");
  expect_error("\"dressing-coordinate-policy\"", "\"other-policy\"", "type");
}

}  // namespace
}  // namespace armscye
