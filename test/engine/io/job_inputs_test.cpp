// Job inputs: the content hashes a sweep result is matched on, and the words for what changed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/job_inputs.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

TEST(JobInputs, HashTheScenarioTheFilesItNamesAndTheProgram) {
  const fs::path d = fs::temp_directory_path() / "armscye_job_inputs_test";
  fs::create_directories(d);
  const std::string policy = (d / "policy.json").string();
  std::ofstream(policy, std::ios::trunc) << "one";
  const std::string text = "policy: {file: " + policy + "}\ngarment: {nodes: 500}\n";
  const YAML::Node scenario = YAML::Load(text);

  FileHashCache cache;
  const JobInputs a = jobInputs(text, scenario, "p1", cache);
  ASSERT_EQ(a.files.size(), 1u);
  EXPECT_EQ(a.files[0].first, policy);
  EXPECT_EQ(a.files[0].second, fileContentHash(policy));
  EXPECT_EQ(inputsDifference(a.toJson(), a), "");

  // Each part on its own changes the hash and is named.
  std::ofstream(policy, std::ios::trunc) << "two";
  FileHashCache fresh;
  const JobInputs b = jobInputs(text, scenario, "p1", fresh);
  EXPECT_NE(a.hash, b.hash);
  EXPECT_EQ(inputsDifference(a.toJson(), b), policy + " changed");
  const JobInputs c = jobInputs(text + "seed: 2\n", scenario, "p1", fresh);
  EXPECT_NE(b.hash, c.hash);
  EXPECT_EQ(inputsDifference(b.toJson(), c), "the scenario changed (base, fixed keys or values)");
  const JobInputs e = jobInputs(text, scenario, "p2", fresh);
  EXPECT_NE(b.hash, e.hash);
  EXPECT_EQ(inputsDifference(b.toJson(), e),
            "the episode program changed (another build or version)");
  EXPECT_EQ(inputsDifference(nullptr, e), "it was recorded before results kept their inputs");

  // A named file that is gone is part of the inputs too.
  fs::remove(policy);
  FileHashCache gone;
  const JobInputs f = jobInputs(text, scenario, "p1", gone);
  EXPECT_EQ(f.files[0].second, "missing");
  EXPECT_EQ(inputsDifference(b.toJson(), f), policy + " is missing now");
  fs::remove_all(d);
}

}  // namespace
}  // namespace armscye
