// End-to-end checks of armscye-sweep with a stand-in episode program: outcomes of crashing and
// hanging episodes, resume after kill -9 and after a torn last line, shards and merge, Slurm
// array variables, the sbatch script, summaries and bad input.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "test/tools/tool_runner.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::runTool;
using test::ToolRun;

const std::string kEpisode = ARMSCYE_FAKE_EPISODE;

/// A fresh folder with base.yaml and spec.yaml (`axes_yaml` is the spec's axes list).
fs::path makeSweep(const std::string& name, const std::string& axes_yaml,
                   const std::string& extra_spec = "", const std::string& fake = "") {
  // Tests run the whole sweep unless they say otherwise, even inside a Slurm array job.
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  fs::path d = test::toolTmpDir("sweep") / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "base.yaml") << "seed: 0\nfake:\n  run_log: " << (d / "runs.log").string()
                                 << "\n"
                                 << fake;
  std::ofstream(d / "spec.yaml") << "base: base.yaml\n" << extra_spec << "axes:\n" << axes_yaml;
  return d;
}

std::string sweepCmd(const fs::path& d, const std::string& extra = "") {
  return "armscye-sweep run --spec " + (d / "spec.yaml").string() + " --out " +
         (d / "out").string() + " --episode " + kEpisode + " " + extra;
}

std::vector<json> lines(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  std::string l;
  while (std::getline(in, l)) {
    if (!l.empty())
      out.push_back(json::parse(l));
  }
  return out;
}

std::map<std::string, int> countIds(const std::vector<json>& rs) {
  std::map<std::string, int> c;
  for (const auto& r : rs)
    ++c[r["job_id"].get<std::string>()];
  return c;
}

/// Starts per job, from the episode's log (one line "<job dir>" per start).
std::map<std::string, int> startsPerJob(const fs::path& d) {
  std::map<std::string, int> c;
  std::ifstream in(d / "runs.log");
  std::string l;
  while (std::getline(in, l))
    ++c[fs::path(l).filename().string()];
  return c;
}

TEST(ArmscyeSweep, CrashAndHangAreOutcomesAndTheSweepGoesOn) {
  const fs::path d =
      makeSweep("outcomes",
                "  - zip:\n"
                "      - {key: fake.crash, values: [false, true, false, false]}\n"
                "      - {key: fake.hang, values: [false, false, true, false]}\n"
                "      - {key: fake.label, values: [success, success, success, slip]}\n",
                "episode_timeout_s: 1\n");
  const ToolRun r = runTool(sweepCmd(d, "--jobs 2"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rs = lines(d / "out" / "results.jsonl");
  ASSERT_EQ(rs.size(), 4u) << r.output;
  std::map<std::string, std::string> label_by_crash_hang;
  for (const auto& x : rs) {
    const json& p = x["params"];
    // params are typed: booleans as booleans, text as text
    label_by_crash_hang[std::string(p["fake.crash"].get<bool>() ? "true" : "false") +
                        (p["fake.hang"].get<bool>() ? "true" : "false") +
                        p["fake.label"].get<std::string>()] = x["label"];
  }
  EXPECT_EQ(label_by_crash_hang["falsefalsesuccess"], "success");
  EXPECT_EQ(label_by_crash_hang["truefalsesuccess"], "crashed");
  EXPECT_EQ(label_by_crash_hang["falsetruesuccess"], "wall_timeout");
  EXPECT_EQ(label_by_crash_hang["falsefalseslip"], "slip");
  for (const auto& x : rs) {
    if (x["label"] == "success") {
      EXPECT_EQ(x["metrics"]["progress_final"], 1.0);
    }
  }
}

TEST(ArmscyeSweep, ExitStatusesBecomeTheRunnersLabels) {
  const fs::path d = makeSweep("exit_codes", "  - {key: fake.exit_code, values: [0, 1, 2, 3]}\n");
  const ToolRun r = runTool(sweepCmd(d, "--jobs 2"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rs = lines(d / "out" / "results.jsonl");
  ASSERT_EQ(rs.size(), 4u) << r.output;
  std::map<int, std::string> label_by_code;
  for (const auto& x : rs) {
    ASSERT_TRUE(x["params"]["fake.exit_code"].is_number_integer()) << x.dump();
    const int code = x["params"]["fake.exit_code"].get<int>();
    EXPECT_EQ(x["exit_code"], code) << x.dump();
    label_by_code[code] = x["label"];
    EXPECT_FALSE(x.contains("metrics")) << x.dump();
  }
  EXPECT_EQ(label_by_code[0], "invalid_result");  // exit 0 without results.json
  EXPECT_EQ(label_by_code[1], "crashed");         // an internal error
  EXPECT_EQ(label_by_code[2], "bad_scenario");
  EXPECT_EQ(label_by_code[3], "setup_failure");
  EXPECT_NE(r.output.find("bad_scenario=1 crashed=1 invalid_result=1 setup_failure=1"),
            std::string::npos)
      << r.output;
}

TEST(ArmscyeSweep, ResumeSkipsFinishedJobsAndIgnoresATornLastLine) {
  const fs::path d = makeSweep(
      "resume", "  - {key: posture.elbow_angle_deg, values: [0, 45, 90]}\n", "repeats: 2\n");
  ASSERT_EQ(runTool(sweepCmd(d, "--jobs 2")).status, 0);
  const fs::path results = d / "out" / "results.jsonl";
  auto rs = lines(results);
  ASSERT_EQ(rs.size(), 6u);

  // Nothing left to do: no episode starts, no new lines.
  ToolRun r = runTool(sweepCmd(d));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ran 0, skipped 6"), std::string::npos) << r.output;
  EXPECT_EQ(lines(results).size(), 6u);
  for (const auto& [id, n] : startsPerJob(d))
    EXPECT_EQ(n, 1) << id;

  // Tear the last line as a kill mid-write would: that job runs again, once; the rest do not.
  std::stringstream all;
  all << std::ifstream(results).rdbuf();
  std::string text = all.str();
  const auto last_start = text.rfind('\n', text.size() - 2) + 1;
  const std::string torn_id = json::parse(text.substr(last_start))["job_id"];
  text.resize(last_start + 25);
  std::ofstream(results, std::ios::trunc) << text;
  r = runTool(sweepCmd(d));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ran 1, skipped 5"), std::string::npos) << r.output;
  rs = lines(results);  // would throw on a glued, unparsable line
  ASSERT_EQ(rs.size(), 6u);
  for (const auto& [id, n] : countIds(rs))
    EXPECT_EQ(n, 1) << id;
  for (const auto& [id, n] : startsPerJob(d))
    EXPECT_EQ(n, id == torn_id ? 2 : 1) << id;
}

TEST(ArmscyeSweep, KillNineMidwayThenResumeLosesNothingAndRunsNothingTwice) {
  const fs::path d = makeSweep(
      "kill9", "  - {key: posture.elbow_angle_deg, range: {start: 0, stop: 90, step: 10}}\n", "",
      "  sleep_s: 0.25\n");
  const fs::path results = d / "out" / "results.jsonl";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string prog = std::string(ARMSCYE_BINARY_DIR) + "/tools/armscye-sweep";
    const std::string spec = (d / "spec.yaml").string(), out = (d / "out").string();
    ::freopen("/dev/null", "w", stderr);
    ::execl(prog.c_str(), prog.c_str(), "run", "--spec", spec.c_str(), "--out", out.c_str(),
            "--episode", kEpisode.c_str(), "--jobs", "2", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait for a few finished jobs, then kill -9 while others run.
  for (int i = 0; i < 2000 && lines(results).size() < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st));
  const auto before = countIds(lines(results));
  ASSERT_GE(before.size(), 3u);
  ASSERT_LT(before.size(), 10u) << "the sweep finished before the kill";

  const ToolRun r = runTool(sweepCmd(d, "--jobs 2"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto after = countIds(lines(results));
  EXPECT_EQ(after.size(), 10u);
  for (const auto& [id, n] : after)
    EXPECT_EQ(n, 1) << id;
  const auto starts = startsPerJob(d);
  for (const auto& [id, n] : before) {
    EXPECT_EQ(after.count(id), 1u) << id;  // not lost
    EXPECT_EQ(starts.at(id), 1) << id;     // not run again
  }
}

TEST(ArmscyeSweep, ShardsMergeIntoTheFullSetOnceEach) {
  const fs::path d = makeSweep(
      "shards", "  - {key: a, values: [1, 2, 3]}\n  - {key: b, values: [x, y]}\n", "repeats: 2\n");
  ASSERT_EQ(runTool(sweepCmd(d, "--shard 0/2 --jobs 2")).status, 0);
  ::setenv("SLURM_ARRAY_TASK_ID", "1", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "2", 1);
  const ToolRun r1 = runTool(sweepCmd(d, "--jobs 2"));
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  ASSERT_EQ(r1.status, 0) << r1.output;
  const auto s0 = countIds(lines(d / "out" / "results.shard-0-of-2.jsonl"));
  const auto s1 = countIds(lines(d / "out" / "results.shard-1-of-2.jsonl"));
  EXPECT_EQ(s0.size(), 6u);
  EXPECT_EQ(s1.size(), 6u);
  for (const auto& [id, n] : s0)
    EXPECT_EQ(s1.count(id), 0u) << id;

  // A shard run again after a merge does nothing; the merge keeps each job once.
  const ToolRun m = runTool("armscye-sweep merge " + (d / "out").string());
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_NE(m.output.find("merged 12 of 12 jobs"), std::string::npos) << m.output;
  const auto merged = countIds(lines(d / "out" / "results.jsonl"));
  EXPECT_EQ(merged.size(), 12u);
  for (const auto& [id, n] : merged)
    EXPECT_EQ(n, 1) << id;
  EXPECT_EQ(runTool("armscye-sweep merge " + (d / "out").string()).status, 0);
  EXPECT_EQ(lines(d / "out" / "results.jsonl").size(), 12u);

  const ToolRun s = runTool("armscye-sweep summarize " + (d / "out").string());
  ASSERT_EQ(s.status, 0) << s.output;
  EXPECT_TRUE(fs::exists(d / "out" / "summary" / "pair_a__b.csv"));
  EXPECT_NE(s.output.find("jobs 12  success 12"), std::string::npos) << s.output;
}

TEST(ArmscyeSweep, SubmitDryRunWritesAnArrayScript) {
  const fs::path d = makeSweep("submit", "  - {key: a, values: [1, 2, 3]}\n");
  const ToolRun r = runTool("armscye-sweep submit --dry-run --tasks 4 --cpus-per-task 2 --spec " +
                            (d / "spec.yaml").string() + " --out " + (d / "out").string() +
                            " --episode " + kEpisode);
  ASSERT_EQ(r.status, 0) << r.output;
  std::stringstream script;
  script << std::ifstream(d / "out" / "sweep.sbatch").rdbuf();
  EXPECT_NE(script.str().find("#SBATCH --array=0-3\n"), std::string::npos) << script.str();
  EXPECT_NE(script.str().find("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  EXPECT_NE(script.str().find(" run --spec "), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "out" / "results.jsonl"));
}

TEST(ArmscyeSweep, BadInputExitsTwoWithFileAndKey) {
  const fs::path d = makeSweep("bad", "  - {key: a, range: {start: 0, stop: 1}}\n");
  ToolRun r = runTool(sweepCmd(d));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((d / "spec.yaml").string() + ":3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("axes[0].range.step: missing"), std::string::npos) << r.output;
  r = runTool(sweepCmd(d, "--shard 2/2"));
  EXPECT_EQ(r.status, 2) << r.output;
  // An axis key below a scalar of the base scenario: refused before any episode runs.
  std::ofstream(d / "spec.yaml", std::ios::trunc)
      << "base: base.yaml\naxes: [{key: seed.x, values: [1]}]\n";
  r = runTool(sweepCmd(d));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("base.yaml: scenario key 'seed.x': 'seed' is not a map"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "runs.log"));
  std::ofstream(d / "spec.yaml", std::ios::trunc) << "base: missing.yaml\naxes: []\n";
  r = runTool(sweepCmd(d));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("base: scenario"), std::string::npos) << r.output;
  r = runTool("armscye-sweep run --spec " + (d / "spec.yaml").string() + " --out x --episode " +
              (d / "no-such-program").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(runTool("armscye-sweep").status, 2);
  EXPECT_EQ(runTool("armscye-sweep summarize " + (d / "nothing").string()).status, 2);
}

std::string readAll(const fs::path& f) {
  std::stringstream ss;
  ss << std::ifstream(f).rdbuf();
  return ss.str();
}

// Issue: a fixed policy file or base scenario used to resume on the old results ("ran 0,
// skipped 2") and summarise them as current.
TEST(ArmscyeSweep, ResultsOnOtherInputsAreStaleRefusedAndRunAgainOnRequest) {
  const fs::path d = makeSweep("stale", "  - {key: a, values: [1, 2]}\n");
  std::ofstream(d / "policy.json") << "{\"version\": 1}\n";
  std::ofstream(d / "base.yaml", std::ios::app) << "policy: {file: policy.json}\n";
  ASSERT_EQ(runTool(sweepCmd(d, "--workers 2")).status, 0);
  ASSERT_EQ(lines(d / "out" / "results.jsonl").size(), 2u);

  // The file the base names changes: refused, nothing runs, the file is named.
  std::ofstream(d / "policy.json", std::ios::trunc) << "{\"version\": 2}\n";
  ToolRun r = runTool(sweepCmd(d));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("2 finished job(s) of this shard ran on other inputs"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find((d / "policy.json").string() + " changed"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--rerun-stale"), std::string::npos) << r.output;
  r = runTool(sweepCmd(d, "--check"));
  EXPECT_EQ(r.status, 2) << r.output;
  for (const auto& [id, n] : startsPerJob(d))
    EXPECT_EQ(n, 1) << id;

  // --rerun-stale runs both again; only the new rows count.
  r = runTool(sweepCmd(d, "--rerun-stale"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ran 2, skipped 0"), std::string::npos) << r.output;
  EXPECT_EQ(lines(d / "out" / "results.jsonl").size(), 4u);
  r = runTool("armscye-sweep summarize " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("jobs 2  success 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ignored 2 result rows"), std::string::npos) << r.output;
  r = runTool(sweepCmd(d));
  EXPECT_NE(r.output.find("ran 0, skipped 2"), std::string::npos) << r.output;

  // The base scenario itself changes (a fixed material, k_x, ...): stale again, and said so.
  std::ofstream(d / "base.yaml", std::ios::app) << "interactive: {k_x: 300}\n";
  r = runTool(sweepCmd(d));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the scenario changed"), std::string::npos) << r.output;
}

TEST(ArmscyeSweep, AnotherEpisodeProgramMakesResultsStale) {
  const fs::path d = makeSweep("stale_program", "  - {key: a, values: [1]}\n");
  const fs::path ep = d / "episode";
  fs::copy_file(kEpisode, ep);
  const std::string cmd = "armscye-sweep run --spec " + (d / "spec.yaml").string() + " --out " +
                          (d / "out").string() + " --episode " + ep.string();
  ASSERT_EQ(runTool(cmd).status, 0);
  EXPECT_NE(readAll(d / "out" / "sweep.json").find("\"program_hash\""), std::string::npos);
  std::ofstream(ep, std::ios::app | std::ios::binary) << "rebuilt";  // still runs, other bytes
  const ToolRun r = runTool(cmd);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the episode program changed"), std::string::npos) << r.output;
}

// Issue: a typo'd axis key ran every job as bad_scenario and exited 0.
TEST(ArmscyeSweep, EveryScenarioIsCheckedBeforeAnyLaunchAndTheAxisIsNamed) {
  const fs::path d = makeSweep("typo",
                               "  - {key: a, values: [1, 2]}\n  - {key: fake.lable, "
                               "values: [x, y]}\n");
  const auto expectRefused = [&](const ToolRun& r) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("spec.yaml: axis 'fake.lable', value 'x': the job scenarios are "
                            "rejected by the episode program: fake.lable: unknown key"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(d / "runs.log"));  // no episode started
    EXPECT_FALSE(fs::exists(d / "out"));       // nothing written
  };
  expectRefused(runTool(sweepCmd(d)));
  expectRefused(runTool(sweepCmd(d, "--check")));
  expectRefused(runTool("armscye-sweep submit --dry-run --tasks 2 --spec " +
                        (d / "spec.yaml").string() + " --out " + (d / "out").string() +
                        " --episode " + kEpisode));

  // A base the episode program rejects is the base's fault, not an axis's.
  std::ofstream(d / "spec.yaml", std::ios::trunc)
      << "base: base.yaml\nfixed: {fake.reject: broken policy}\naxes: [{key: a, values: [1]}]\n";
  ToolRun r = runTool(sweepCmd(d, "--check"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("base: " + (d / "base.yaml").string() +
                          " (with the spec's fixed keys and seed) is rejected by the episode "
                          "program: fake.reject: broken policy"),
            std::string::npos)
      << r.output;

  // All valid: --check says so and writes nothing.
  std::ofstream(d / "spec.yaml", std::ios::trunc)
      << "base: base.yaml\naxes: [{key: a, values: [1, 2, 3]}]\n";
  r = runTool(sweepCmd(d, "--check"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("3 jobs in shard valid; 0 finished, 0 stale, 3 to run"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

#ifdef ARMSCYE_DRESS
// The same with the real episode program and the typo in the shipped default scenario.
TEST(ArmscyeSweep, ArmscyeDressRejectsATypodScenarioKeyBeforeTheSweepRuns) {
  const fs::path d = test::toolTmpDir("sweep") / "dress_typo";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "spec.yaml") << "base: " << ARMSCYE_SOURCE_DIR
                                 << "/assets/scenarios/default.yaml\n"
                                    "axes: [{key: posture.elbow_angel_deg, values: [90, 120]}]\n";
  const ToolRun r = runTool("armscye-sweep run --check --spec " + (d / "spec.yaml").string() +
                            " --out " + (d / "out").string() + " --episode " + ARMSCYE_DRESS);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("axis 'posture.elbow_angel_deg', value '90': the job scenarios are "
                          "rejected by the episode program: posture.elbow_angel_deg: unknown key"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}
#endif

// Issue: the spec's default `seed: 1` silently replaced the base scenario's own seed.
TEST(ArmscyeSweep, SeedsStartFromTheBasesOwnUnlessTheSpecGivesOne) {
  const fs::path d = makeSweep("seeds", "  - {key: a, values: [1]}\n", "repeats: 2\n");
  std::string base = readAll(d / "base.yaml");
  base.replace(base.find("seed: 0"), 7, "seed: 7");
  std::ofstream(d / "base.yaml", std::ios::trunc) << base;
  ToolRun r = runTool(sweepCmd(d));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("seeds 7 + repeat (the base scenario's seed)"), std::string::npos)
      << r.output;
  std::set<double> seeds;
  for (const auto& x : lines(d / "out" / "results.jsonl")) {
    EXPECT_EQ(x["seed"].get<double>(), x["metrics"]["seed_echo"].get<double>());
    seeds.insert(x["seed"].get<double>());
  }
  EXPECT_EQ(seeds, (std::set<double>{7, 8}));

  // A seed in the spec wins, and the run says whose seed it replaces.
  fs::remove_all(d / "out");
  std::ofstream(d / "spec.yaml", std::ios::trunc)
      << "base: base.yaml\nseed: 3\nrepeats: 2\naxes: [{key: a, values: [1]}]\n";
  r = runTool(sweepCmd(d));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("seeds 3 + repeat (the spec's seed, replacing the base scenario's seed "
                          "7)"),
            std::string::npos)
      << r.output;
  seeds.clear();
  for (const auto& x : lines(d / "out" / "results.jsonl"))
    seeds.insert(x["metrics"]["seed_echo"].get<double>());
  EXPECT_EQ(seeds, (std::set<double>{3, 4}));
}

}  // namespace
}  // namespace armscye
