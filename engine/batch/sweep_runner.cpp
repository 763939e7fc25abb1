#include "engine/batch/sweep_runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/batch/child_process.hpp"
#include "engine/batch/job_labels.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/sweep_summary.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;

void onStopSignal(int) {
  g_stop = 1;
}

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Writes through a temporary file unique to this process and a rename: shards of one sweep
/// may write the same file at the same time.
void writeAtomic(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out)
      throw std::runtime_error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

/// Cuts a torn last line (no newline) so the next append starts a line of its own.
void cutTornTail(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || size == 0)
    return;
  std::ifstream in(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!all.empty() && all.back() == '\n')
    return;
  const auto nl = all.rfind('\n');
  fs::resize_file(path, nl == std::string::npos ? 0 : nl + 1);
}

std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0)
    return "--";
  const auto t = static_cast<long>(std::lround(s));
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

/// The outcome line of a reaped job: the runner's label (job_labels.hpp) when the episode did not
/// end cleanly, else the label, metrics and wall time of its results.json.
json outcome(const SweepJob& job, const Shard& shard, const fs::path& job_dir,
             const ChildEnd& end) {
  json line;
  line["job_id"] = job.id;
  line["index"] = job.index;
  json params = json::object();
  for (const auto& [k, v] : job.params)
    params[k] = typedParamValue(v);  // 60 and true as JSON numbers and booleans
  line["params"] = params;
  line["seed"] = job.seed;
  line["repeat"] = job.repeat;
  line["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  line["process_wall_time_s"] = end.wall_s;
  if (!end.timed_out) {
    if (end.signal != 0)
      line["signal"] = end.signal;
    else
      line["exit_code"] = end.exit_code;
  }
  std::string label(failureLabel(end));
  if (label.empty()) {
    label = job_label::kInvalidResult;
    std::ifstream in(job_dir / "results.json");
    const json r = json::parse(in, nullptr, false);
    if (!r.is_discarded() && r.is_object() && r.contains("label") && r["label"].is_string()) {
      label = r["label"].get<std::string>();
      if (r.contains("metrics") && r["metrics"].is_object())
        line["metrics"] = r["metrics"];
      if (r.contains("wall_time_s") && r["wall_time_s"].is_number())
        line["episode_wall_time_s"] = r["wall_time_s"];
    }
  }
  line["label"] = label;
  return line;
}

}  // namespace

std::string resultsFileName(const Shard& shard) {
  if (shard.count <= 1)
    return "results.jsonl";
  return "results.shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) +
         ".jsonl";
}

std::vector<json> readResultsFile(const fs::path& path, std::size_t* bad_lines) {
  std::vector<json> out;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return out;
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t bad = 0, pos = 0;
  while (pos < all.size()) {
    const auto nl = all.find('\n', pos);
    if (nl == std::string::npos)
      break;  // torn last line: the writer died mid-line
    const std::string line = all.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty())
      continue;
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("job_id") || !j["job_id"].is_string()) {
      ++bad;
      continue;
    }
    out.push_back(std::move(j));
  }
  if (bad_lines)
    *bad_lines = bad;
  return out;
}

std::vector<json> readSweepResults(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.rfind("results", 0) == 0 && e.path().extension() == ".jsonl")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  // results.jsonl (a merge, or an unsharded run) sorts first among "results*".
  std::vector<json> out;
  std::set<std::string> seen;
  for (const auto& f : files) {
    for (auto& j : readResultsFile(f)) {
      if (seen.insert(j["job_id"].get<std::string>()).second)
        out.push_back(std::move(j));
    }
  }
  return out;
}

void writeSweepManifest(const fs::path& dir, const SweepSpec& spec, std::size_t job_count) {
  json m;
  m["format_version"] = 1;
  m["name"] = spec.name;
  m["spec"] = spec.spec_path.string();
  m["base_scenario"] = spec.base_scenario.string();
  m["seed_key"] = spec.seed_key;
  m["repeats"] = spec.repeats;
  m["jobs"] = job_count;
  json axes = json::array();
  for (const auto& a : spec.axes)
    axes.push_back({{"key", a.key}, {"values", a.values}, {"zip_group", a.zip_group}});
  m["axes"] = axes;
  fs::create_directories(dir);
  writeAtomic(dir / "sweep.json", m.dump(2) + "\n");
}

fs::path findExecutable(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos) {
    const fs::path p = fs::absolute(name_or_path);
    return ::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p) ? p : fs::path();
  }
  const char* env = std::getenv("PATH");
  std::stringstream ss(env ? env : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name_or_path;
    if (::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p))
      return fs::absolute(p);
  }
  return {};
}

SweepRunStats runSweep(const SweepSpec& spec, const std::vector<SweepJob>& jobs,
                       const SweepRunConfig& config) {
  const auto t0 = Clock::now();
  SweepRunStats stats;
  const fs::path dir = fs::absolute(config.out_dir);
  fs::create_directories(dir / "jobs");
  writeSweepManifest(dir, spec, jobs.size());

  // Resume: every job any results file of this folder records as finished is skipped.
  const fs::path results_path = dir / resultsFileName(config.shard);
  cutTornTail(results_path);
  std::set<std::string> finished;
  for (const auto& j : readSweepResults(dir))
    finished.insert(j["job_id"].get<std::string>());

  const std::vector<SweepJob> mine = shardJobs(jobs, config.shard);
  std::deque<const SweepJob*> pending;
  for (const auto& j : mine) {
    if (finished.count(j.id))
      ++stats.skipped;
    else
      pending.push_back(&j);
  }
  stats.jobs_in_shard = mine.size();
  int workers =
      config.workers > 0 ? config.workers : static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  workers = std::max(1, workers);
  stats.workers = workers;
  const double timeout_s =
      config.episode_timeout_s > 0.0 ? config.episode_timeout_s : spec.episode_timeout_s;

  const YAML::Node base = loadBaseScenario(spec);
  // Every job sets the same keys: one scenario shows a clash with the base (InputError) before
  // any episode starts.
  if (!pending.empty())
    jobScenario(spec, base, *pending.front());
  const int results_fd =
      ::open(results_path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (results_fd < 0)
    throw std::runtime_error(results_path.string() + ": cannot open: " + std::strerror(errno));

  const std::string episode = config.episode.string();
  const std::string render = spec.render;

  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {};
  struct sigaction old_term {};
  g_stop = 0;
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);

  std::vector<Child> running;
  std::map<pid_t, const SweepJob*> job_of;
  const std::size_t total = mine.size();
  std::size_t done = stats.skipped;
  auto last_draw = Clock::now() - std::chrono::seconds(10);

  const auto draw = [&](bool force) {
    if (!config.log || !config.progress_bar)
      return;
    if (!force && secondsSince(last_draw) < 0.5)
      return;
    last_draw = Clock::now();
    const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const int width = 30;
    const int filled = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar += std::string(static_cast<std::size_t>(width - filled), '-');
    const double elapsed = secondsSince(t0);
    const double eta =
        stats.ran ? elapsed / static_cast<double>(stats.ran) * static_cast<double>(total - done)
                  : NAN;
    std::string counts;
    for (const auto& [l, n] : stats.labels)
      counts += " " + l + " " + std::to_string(n);
    std::fprintf(config.log, "\r\033[K[%s] %zu/%zu %3.0f%% ETA %s running %zu%s", bar.c_str(), done,
                 total, 100.0 * frac, formatDuration(eta).c_str(), running.size(), counts.c_str());
    std::fflush(config.log);
  };

  const auto start = [&](const SweepJob* job) {
    const fs::path job_dir = dir / "jobs" / job->id;
    fs::remove_all(job_dir);  // a killed earlier attempt's leftovers
    fs::create_directories(job_dir);
    {
      YAML::Emitter em;
      em << jobScenario(spec, base, *job);
      std::ofstream(job_dir / "scenario.yaml") << em.c_str() << "\n";
    }
    ChildOptions options;
    options.wall_limit_s = timeout_s;
    options.log_file = job_dir / "episode.log";
    options.null_stdin = true;
    // --no-geometry: a sweep of hundreds of episodes would write megabytes of cloth nodes each
    const Child c = startCommand({episode, "--scenario", (job_dir / "scenario.yaml").string(),
                                  "--out", job_dir.string(), "--render", render, "--no-geometry"},
                                 options);
    running.push_back(c);
    job_of[c.pid] = job;
  };

  const auto finish = [&](const ChildEnd& end) {
    const auto it = job_of.find(end.pid);
    const SweepJob* job = it->second;
    job_of.erase(it);
    const double process_s = end.wall_s;
    const json line = outcome(*job, config.shard, dir / "jobs" / job->id, end);
    const std::string text = line.dump() + "\n";
    // One write per line (O_APPEND) and an fsync: a finished job survives a kill or power cut.
    if (::write(results_fd, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
      throw std::runtime_error(results_path.string() + ": write failed");
    ::fsync(results_fd);
    const std::string label = line["label"].get<std::string>();
    ++stats.labels[label];
    ++stats.ran;
    ++done;
    stats.process_sum_s += process_s;
    if (line.contains("episode_wall_time_s")) {
      ++stats.timed;
      stats.episode_sum_s += line["episode_wall_time_s"].get<double>();
      stats.timed_process_sum_s += process_s;
    }
    if (config.log && !config.progress_bar) {
      std::fprintf(config.log, "armscye-sweep: [%zu/%zu] %s %s %.2f s\n", done, total,
                   job->id.c_str(), label.c_str(), process_s);
      std::fflush(config.log);
    }
    draw(true);
  };

  try {
    while (!pending.empty() || !running.empty()) {
      if (g_stop) {
        // Interrupted jobs are not finished: they run again on resume.
        stats.interrupted = true;
        killAll(running);
        break;
      }
      while (static_cast<int>(running.size()) < workers && !pending.empty()) {
        start(pending.front());
        pending.pop_front();
      }
      // A short wait: the stop flag and the progress bar are looked at between waits.
      if (const std::optional<ChildEnd> end = waitAny(running, 0.05))
        finish(*end);
      else
        draw(false);
    }
  } catch (...) {
    killAll(running);  // a failed write or start: no episode outlives the sweep
    ::close(results_fd);
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    throw;
  }
  ::close(results_fd);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  if (config.log && config.progress_bar) {
    draw(true);
    std::fprintf(config.log, "\n");
  }
  stats.wall_s = secondsSince(t0);
  return stats;
}

std::size_t mergeResults(const std::vector<fs::path>& inputs, const fs::path& out_file) {
  std::vector<json> all;
  std::set<std::string> seen;
  for (const auto& in : inputs) {
    std::vector<json> rows;
    if (fs::is_directory(in))
      rows = readSweepResults(in);
    else if (fs::exists(in))
      rows = readResultsFile(in);
    else
      throw InputError(in.string() + ": no such folder or file");
    for (auto& j : rows) {
      if (seen.insert(j["job_id"].get<std::string>()).second)
        all.push_back(std::move(j));
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const json& a, const json& b) {
    const auto ia = a.value("index", std::size_t{0}), ib = b.value("index", std::size_t{0});
    if (ia != ib)
      return ia < ib;
    return a["job_id"].get<std::string>() < b["job_id"].get<std::string>();
  });
  std::string text;
  for (const auto& j : all)
    text += j.dump() + "\n";
  if (out_file.has_parent_path())
    fs::create_directories(out_file.parent_path());
  writeAtomic(out_file, text);
  return all.size();
}

}  // namespace armscye
