// Stand-in for armscye-dress in the sweep tests: same command line and results.json contract,
// behaviour chosen by scenario keys:
//   fake.label      label to report (default "success")
//   fake.sleep_s    sleep before finishing [s]
//   fake.busy_s     busy CPU work before finishing [s of process CPU time] (throughput)
//   fake.crash      true: abort()
//   fake.hang       true: sleep forever
//   fake.exit_code  exit with this code without writing results (0: no results.json, 2: a bad
//                   scenario, 3: a valid scenario that cannot be built;
//                   engine/batch/job_labels.hpp)
//   fake.run_log    append "<out dir>\n" here when starting (tests count runs per job; not
//                   "*file": the sweep hashes the files such keys name as inputs)
//   fake.fail_above {key: dotted.key, max: X}: label "stuck_at_elbow" when that key > X
//   fake.reject     a message: `--check` rejects the scenario with it
// Usage: armscye_fake_episode --scenario S.yaml --out DIR [--render none|snapshots|video]
//        [--no-geometry] (other options are ignored)
//        armscye_fake_episode --check S1.yaml [S2.yaml ...]: armscye-dress's check contract,
//        one JSON line per file ({"scenario", "valid", "error"}); an unknown key under `fake`
//        or fake.reject is invalid; exit 2 when any is.
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

namespace {

YAML::Node dotted(const YAML::Node& root, const std::string& key) {
  YAML::Node n = YAML::Clone(root);
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot - start);
    if (!n.IsMap() || !n[part])
      return YAML::Node();
    n = YAML::Node(n[part]);
    if (dot == std::string::npos)
      return n;
    start = dot + 1;
  }
}

/// The check of one scenario: empty when valid, else why not.
std::string checkOne(const std::string& path) {
  YAML::Node s;
  try {
    s = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return path + ": " + e.what();
  }
  if (!s.IsMap())
    return path + ": expected a map";
  const YAML::Node fake = s["fake"];
  if (!fake)
    return "";
  if (!fake.IsMap())
    return path + ":1:1: fake: expected a map";
  for (const auto& kv : fake) {
    const std::string k = kv.first.as<std::string>();
    if (k == "reject")
      return path + ":" + std::to_string(kv.first.Mark().line + 1) +
             ":1: fake.reject: " + kv.second.as<std::string>();
    static const char* const known[] = {"label", "sleep_s",   "busy_s",  "crash",
                                        "hang",  "exit_code", "run_log", "fail_above"};
    bool ok = false;
    for (const char* n : known)
      ok = ok || k == n;
    if (!ok)
      return path + ":" + std::to_string(kv.first.Mark().line + 1) + ":3: fake." + k +
             ": unknown key";
  }
  return "";
}

int check(int argc, char** argv) {
  int status = 0;
  for (int i = 2; i < argc; ++i) {
    const std::string error = checkOne(argv[i]);
    nlohmann::json line = {{"scenario", argv[i]}, {"valid", error.empty()}};
    if (!error.empty()) {
      line["error"] = error;
      status = 2;
    }
    std::printf("%s\n", line.dump().c_str());
  }
  return status;
}

int run(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--check")
    return check(argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  std::string scenario, out;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--scenario")
      scenario = argv[i + 1];
    else if (a == "--out")
      out = argv[i + 1];
  }
  if (scenario.empty() || out.empty()) {
    std::fprintf(stderr, "usage: fake_episode --scenario S --out DIR\n");
    return 2;
  }
  YAML::Node s;
  try {
    s = YAML::LoadFile(scenario);
  } catch (const YAML::Exception& e) {
    std::fprintf(stderr, "%s: %s\n", scenario.c_str(), e.what());
    return 2;
  }
  const YAML::Node fake = s["fake"];
  const auto get = [&](const char* k) { return fake ? fake[k] : YAML::Node(); };

  if (const YAML::Node log = get("run_log")) {
    const std::string line = out + "\n";
    const int fd = ::open(log.as<std::string>().c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
    if (fd >= 0) {
      [[maybe_unused]] const auto w = ::write(fd, line.data(), line.size());
      ::close(fd);
    }
  }
  if (get("exit_code"))
    return get("exit_code").as<int>();
  if (get("crash") && get("crash").as<bool>())
    std::abort();
  if (get("hang") && get("hang").as<bool>()) {
    while (true)
      std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  if (get("busy_s")) {
    // CPU time, not wall time: on a loaded machine the episode takes longer, as a real one would.
    const double busy = get("busy_s").as<double>();
    volatile double x = 0.0;
    while (static_cast<double>(std::clock()) / CLOCKS_PER_SEC < busy) {
      for (int i = 0; i < 10000; ++i)
        x = x + 1e-9 * i;
    }
  }
  if (get("sleep_s"))
    std::this_thread::sleep_for(std::chrono::duration<double>(get("sleep_s").as<double>()));

  std::string label = get("label") ? get("label").as<std::string>() : "success";
  if (const YAML::Node f = get("fail_above")) {
    const YAML::Node v = dotted(s, f["key"].as<std::string>());
    if (v && v.as<double>() > f["max"].as<double>())
      label = "stuck_at_elbow";
  }
  const double seed = s["seed"] ? s["seed"].as<double>() : 0.0;
  nlohmann::json r;
  r["format_version"] = 1;
  r["label"] = label;
  r["events"] = nlohmann::json::array();
  r["metrics"] = {{"progress_final", label == "success" ? 1.0 : 0.5}, {"seed_echo", seed}};
  r["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::filesystem::path dir(out);
  std::filesystem::create_directories(dir);
  {
    std::ofstream o(dir / "results.json.tmp");
    o << r.dump(2) << "\n";
  }
  std::filesystem::rename(dir / "results.json.tmp", dir / "results.json");
  return 0;
}

}  // namespace

// An exception nothing expected still ends the process with SIGABRT, as std::terminate would.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fake_episode: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "fake_episode: unknown exception\n");
  }
  std::abort();
}
