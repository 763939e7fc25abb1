// Sweep specs: parsing, job expansion, stable IDs, scenarios, shards and the error messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "engine/io/csv_table.hpp"
#include "engine/io/sweep_spec.hpp"

namespace armscye {
namespace {

const std::filesystem::path kSpec = "/sweeps/spec.yaml";

std::string errorOf(const std::string& yaml) {
  try {
    parseSweepSpec(yaml, kSpec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepSpec, CrossesAxesZipsGroupsAndRepeats) {
  const SweepSpec spec = parseSweepSpec(R"(
base: ../scenarios/default.yaml
repeats: 3
seed: 10
axes:
  - key: interactive.stretch
    values: [true, false]
  - zip:
      - {key: noise.calibration_translation_m, values: [0.0, 0.01, 0.02]}
      - {key: noise.calibration_rotation_deg, values: [0, 1, 2]}
)",
                                        kSpec);
  EXPECT_EQ(spec.base_scenario, std::filesystem::path("/scenarios/default.yaml"));
  EXPECT_EQ(spec.name, "spec");
  const auto jobs = expandJobs(spec);
  ASSERT_EQ(jobs.size(), 2u * 3u * 3u);
  // Last dimension fastest, repeats innermost; zipped keys move together.
  EXPECT_EQ(jobs[0].params[0].second, "true");
  EXPECT_EQ(jobs[0].seed, 10);
  EXPECT_EQ(jobs[2].seed, 12);
  EXPECT_EQ(jobs[3].params[1].second, "0.01");
  EXPECT_EQ(jobs[3].params[2].second, "1");
  EXPECT_EQ(jobs[9].params[0].second, "false");
  std::set<std::string> ids;
  for (const auto& j : jobs) {
    EXPECT_EQ(j.id.size(), 16u);
    ids.insert(j.id);
  }
  EXPECT_EQ(ids.size(), jobs.size());
}

TEST(SweepSpec, SameSpecSameJobIdsAndIdsIgnoreParameterOrder) {
  const std::string text = R"(
base: /b.yaml
axes:
  - {key: a.x, range: {start: 0, stop: 0.3, step: 0.1}}
  - {key: k, random: {min: 100, max: 1000, count: 5}}
)";
  const auto a = expandJobs(parseSweepSpec(text, kSpec));
  const auto b = expandJobs(parseSweepSpec(text, kSpec));
  ASSERT_EQ(a.size(), 4u * 5u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].params, b[i].params);
  }
  EXPECT_EQ(jobId({{"a", "1"}, {"b", "2"}}), jobId({{"b", "2"}, {"a", "1"}}));
  EXPECT_NE(jobId({{"a", "1"}, {"b", "2"}}), jobId({{"a", "2"}, {"b", "1"}}));
}

TEST(SweepSpec, RangeIncludesStopAndRandomSamplesStayInRange) {
  const SweepSpec spec = parseSweepSpec(R"(
base: /b.yaml
seed: 4
axes:
  - {key: a, range: {start: 0, stop: 0.3, step: 0.1}}
  - {key: b, random: {min: 2, max: 50, count: 20, log: true}}
  - {key: c, random: {min: 1, max: 6, count: 30, integer: true}}
)",
                                        kSpec);
  EXPECT_EQ(spec.axes[0].values, (std::vector<std::string>{"0", "0.1", "0.2", "0.3"}));
  ASSERT_EQ(spec.axes[1].values.size(), 20u);
  std::set<std::string> distinct;
  for (const auto& v : spec.axes[1].values) {
    const double x = std::stod(v);
    EXPECT_GE(x, 2.0);
    EXPECT_LE(x, 50.0);
    distinct.insert(v);
  }
  EXPECT_GT(distinct.size(), 15u);
  for (const auto& v : spec.axes[2].values) {
    EXPECT_EQ(v.find('.'), std::string::npos) << v;
    EXPECT_GE(std::stoi(v), 1);
    EXPECT_LE(std::stoi(v), 6);
  }
  // Another spec seed draws other samples.
  const SweepSpec other = parseSweepSpec(R"(
base: /b.yaml
seed: 5
axes:
  - {key: b, random: {min: 2, max: 50, count: 20, log: true}}
)",
                                         kSpec);
  EXPECT_NE(other.axes[0].values, spec.axes[1].values);
}

TEST(SweepSpec, ErrorsNameFileLineAndKey) {
  EXPECT_NE(errorOf("axes: []\n").find("/sweeps/spec.yaml:1:1: base: missing"), std::string::npos)
      << errorOf("axes: []\n");
  const std::string step =
      errorOf("base: b.yaml\naxes:\n  - key: a\n    range: {start: 0, stop: 1, step: 0}\n");
  EXPECT_NE(step.find(":4:"), std::string::npos) << step;
  EXPECT_NE(step.find("axes[0].range.step: expected a positive number"), std::string::npos) << step;
  const std::string zip = errorOf(
      "base: b.yaml\naxes:\n  - zip:\n      - {key: a, values: [1, 2]}\n"
      "      - {key: b, values: [1]}\n");
  EXPECT_NE(zip.find("axes[0].zip[1]: zipped axes need equal lengths"), std::string::npos) << zip;
  EXPECT_NE(errorOf("base: b.yaml\naxis: []\n").find("axis: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("base: b.yaml\naxes:\n  - {key: a, values: [1]}\n  - {key: a, values: [2]}\n")
                .find("'a' appears twice"),
            std::string::npos);
  EXPECT_NE(errorOf("base: b.yaml\naxes: [ {key: a, values: [1, {x: 1}]} ]\n")
                .find("axes[0].values[1]: expected a scalar"),
            std::string::npos);
  // a span no integer holds (fuzz regression: the count overflowed its cast)
  EXPECT_NE(errorOf("base: b.yaml\naxes:\n  - {key: a, range: {start: 0, stop: 1e300, step: 1}}\n")
                .find("more than 100000 values"),
            std::string::npos);
  EXPECT_NE(errorOf("base: [b\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(errorOf("base: b.yaml\naxes:\n  - {key: a., values: [1]}\n").find("dotted key path"),
            std::string::npos);
}

TEST(SweepSpec, JobScenarioSetsKeysAndMakesFilePathsAbsolute) {
  SweepSpec spec = parseSweepSpec(R"(
base: ../scenarios/default.yaml
fixed: {human.mode: static}
axes:
  - {key: posture.elbow_angle_deg, values: [30]}
  - {key: interactive.stretch, values: [false]}
)",
                                  kSpec);
  const YAML::Node base = YAML::Load(
      "seed: 0\nposture: {elbow_angle_deg: 90, upper_arm_pitch_deg: 10}\n"
      "garment: {file: garments/sleeve.obj}\npolicy: {file: /abs/policy.json}\n");
  const auto jobs = expandJobs(spec);
  ASSERT_EQ(jobs.size(), 1u);
  const YAML::Node s = jobScenario(spec, base, jobs[0]);
  EXPECT_EQ(s["posture"]["elbow_angle_deg"].as<double>(), 30.0);
  EXPECT_EQ(s["posture"]["upper_arm_pitch_deg"].as<double>(), 10.0);
  EXPECT_FALSE(s["interactive"]["stretch"].as<bool>());
  EXPECT_EQ(s["human"]["mode"].as<std::string>(), "static");
  EXPECT_EQ(s["seed"].as<int>(), 1);
  EXPECT_EQ(s["garment"]["file"].as<std::string>(), "/scenarios/garments/sleeve.obj");
  EXPECT_EQ(s["policy"]["file"].as<std::string>(), "/abs/policy.json");
  EXPECT_EQ(base["posture"]["elbow_angle_deg"].as<double>(), 90.0);  // the base is untouched

  YAML::Node scalar_root = YAML::Load("a: 1\n");
  EXPECT_THROW(setDottedKey(scalar_root, "a.b", "2"), InputError);
}

TEST(SweepSpec, ShardsPartitionTheJobs) {
  const auto jobs = expandJobs(parseSweepSpec(
      "base: /b.yaml\nrepeats: 2\naxes: [{key: a, values: [1, 2, 3, 4, 5]}]\n", kSpec));
  std::multiset<std::string> seen;
  for (int i = 0; i < 3; ++i) {
    for (const auto& j : shardJobs(jobs, parseShard(std::to_string(i) + "/3")))
      seen.insert(j.id);
  }
  EXPECT_EQ(seen.size(), jobs.size());
  for (const auto& j : jobs)
    EXPECT_EQ(seen.count(j.id), 1u);
  EXPECT_THROW(parseShard("3/3"), InputError);
  EXPECT_THROW(parseShard("1/0"), InputError);
  EXPECT_THROW(parseShard("1/2x"), InputError);
  EXPECT_THROW(parseShard("-1/2"), InputError);
}

TEST(SweepSpec, ShippedSweepsLoadAndHaveTheirDocumentedSizes) {
  const std::filesystem::path dir = std::filesystem::path(ARMSCYE_SOURCE_DIR) / "assets/sweeps";
  int n_specs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml")
      continue;
    ++n_specs;
    SCOPED_TRACE(e.path().string());
    const SweepSpec spec = loadSweepSpec(e.path());
    const auto jobs = expandJobs(spec);
    // The header comment says "# jobs: N (...)".
    std::ifstream in(e.path());
    std::string line;
    std::size_t documented = 0;
    while (std::getline(in, line)) {
      if (line.rfind("# jobs: ", 0) == 0)
        documented = std::stoul(line.substr(8));
    }
    EXPECT_EQ(jobs.size(), documented);
    EXPECT_LE(jobs.size(), 30u);  // small by default
    const YAML::Node s = jobScenario(spec, loadBaseScenario(spec), jobs.back());
    for (const auto& [key, value] : jobs.back().params) {
      YAML::Node n = s;
      std::size_t start = 0;
      for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
        n.reset(n[key.substr(start, dot - start)]);
      EXPECT_EQ(n[key.substr(start)].Scalar(), value) << key;
    }
    if (s["policy"] && s["policy"]["file"]) {
      EXPECT_TRUE(std::filesystem::path(s["policy"]["file"].Scalar()).is_absolute());
    }
  }
  EXPECT_EQ(n_specs, 15);
}

TEST(SweepSpec, JobSeedsStartFromTheBaseScenarioUnlessTheSpecGivesOne) {
  const std::string axes = "base: b.yaml\nrepeats: 2\naxes: [{key: a, values: [1]}]\n";
  SweepSpec spec = parseSweepSpec(axes, kSpec);
  applyBaseSeed(spec, YAML::Load("seed: 7\n"));
  EXPECT_EQ(spec.seed_source, "base");
  std::vector<SweepJob> jobs = expandJobs(spec);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].seed, 7);
  EXPECT_EQ(jobs[1].seed, 8);
  EXPECT_EQ(jobScenario(spec, YAML::Load("seed: 7\n"), jobs[1])["seed"].as<int>(), 8);

  spec = parseSweepSpec(axes, kSpec);
  applyBaseSeed(spec, YAML::Load("arm: {preset: human1}\n"));  // no seed anywhere: 1
  EXPECT_EQ(spec.seed_source, "default");
  EXPECT_EQ(expandJobs(spec)[0].seed, 1);

  spec = parseSweepSpec("seed: 3\n" + axes, kSpec);  // the spec's own seed wins, base recorded
  applyBaseSeed(spec, YAML::Load("seed: 7\n"));
  EXPECT_EQ(spec.seed_source, "spec");
  EXPECT_EQ(spec.base_seed, 7);
  EXPECT_EQ(expandJobs(spec)[0].seed, 3);

  spec = parseSweepSpec("seed_key: noise.seed\n" + axes, kSpec);
  applyBaseSeed(spec, YAML::Load("noise: {seed: 40}\n"));
  EXPECT_EQ(expandJobs(spec)[1].seed, 41);
  try {
    applyBaseSeed(spec, YAML::Load("noise: {seed: 1.5}\n"));
    ADD_FAILURE() << "a fractional seed was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noise.seed: expected an integer seed"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace armscye
