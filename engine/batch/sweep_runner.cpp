#include "engine/batch/sweep_runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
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
#include "engine/io/errors.hpp"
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
json outcome(const SweepJob& job, const JobInputs& inputs, const Shard& shard,
             const fs::path& job_dir, const ChildEnd& end) {
  json line;
  line["job_id"] = job.id;
  line["inputs_hash"] = inputs.hash;
  line["inputs"] = inputs.toJson();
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

std::string describeJob(const SweepJob& job) {
  std::string p;
  for (const auto& [k, v] : job.params)
    p += (p.empty() ? "" : ", ") + k + "=" + v;
  return "job " + job.id + " (" + (p.empty() ? "no axes" : p) + ", seed " +
         std::to_string(job.seed) + ")";
}

std::string emitYaml(const YAML::Node& node) {
  YAML::Emitter em;
  em << node;
  return std::string(em.c_str()) + "\n";
}

/// The episode program's message without the scratch file's name and line (they mean nothing to
/// the user): "/tmp/.../3f.yaml:4:3: posture.x: unknown key" -> "posture.x: unknown key".
std::string stripScratchPath(std::string msg, const std::string& path) {
  if (msg.rfind(path + ":", 0) != 0)
    return msg;
  msg.erase(0, path.size() + 1);
  for (int field = 0; field < 2; ++field) {  // ":line" and ":column" when present
    std::size_t i = 0;
    while (i < msg.size() && std::isdigit(static_cast<unsigned char>(msg[i])))
      ++i;
    if (i == 0 || i >= msg.size() || msg[i] != ':')
      break;
    msg.erase(0, i + 1);
  }
  while (!msg.empty() && msg.front() == ' ')
    msg.erase(0, 1);
  return msg;
}

/// One scenario file for the episode program's check and what it said.
struct CheckItem {
  fs::path file;
  bool answered = false;
  bool valid = false;
  std::string error;
  std::vector<std::string> warnings;
};

/// Runs `EPISODE --check FILE...` over `items` in batches (up to `workers` processes at once) and
/// records each file's verdict. A batch that gives no verdict for a file (a program without
/// --check, a crash) is an InputError naming the program and its output.
void checkScenarios(const fs::path& episode, std::vector<CheckItem>& items, int workers,
                    double timeout_s, const fs::path& scratch) {
  constexpr std::size_t kBatch = 200;  // files per process: start-up (~0.2 s) is the cost
  std::vector<std::pair<std::size_t, std::size_t>> batches;
  for (std::size_t b = 0; b < items.size(); b += kBatch)
    batches.emplace_back(b, std::min(items.size(), b + kBatch));
  std::map<std::string, CheckItem*> by_path;
  for (auto& it : items)
    by_path[it.file.string()] = &it;

  std::vector<Child> running;
  std::map<pid_t, std::size_t> batch_of;
  std::size_t next = 0;
  const auto read = [&](const ChildEnd& end) {
    const std::size_t b = batch_of.at(end.pid);
    const fs::path log = scratch / ("check-" + std::to_string(b) + ".log");
    std::ifstream in(log);
    std::string line, other;
    while (std::getline(in, line)) {
      const json j = line.empty() || line[0] != '{' ? json() : json::parse(line, nullptr, false);
      if (!j.is_object() || !j.contains("scenario") || !j["scenario"].is_string()) {
        if (other.size() < 2000)
          other += line + "\n";
        continue;
      }
      const auto it = by_path.find(j["scenario"].get<std::string>());
      if (it == by_path.end())
        continue;
      it->second->answered = true;
      it->second->valid = j.value("valid", false);
      it->second->error = j.value("error", std::string("rejected (no reason given)"));
      if (j.contains("warnings") && j["warnings"].is_array())
        for (const auto& w : j["warnings"])
          if (w.is_string())
            it->second->warnings.push_back(w.get<std::string>());
    }
    for (std::size_t i = batches[b].first; i < batches[b].second; ++i) {
      if (!items[i].answered) {
        const std::string how = end.timed_out ? "ran past " + std::to_string(timeout_s) + " s"
                                : end.signal != 0
                                    ? "was killed by signal " + std::to_string(end.signal)
                                    : "exited with status " + std::to_string(end.exit_code);
        throw InputError("episode program " + episode.string() + ": `--check` gave no verdict on " +
                         "the job scenarios (it " + how + "); the sweep checks every scenario " +
                         "with it before running any (see README, Sweeps). Its output:\n" + other);
      }
    }
  };
  while (next < batches.size() || !running.empty()) {
    while (static_cast<int>(running.size()) < workers && next < batches.size()) {
      std::vector<std::string> argv = {episode.string(), "--check"};
      for (std::size_t i = batches[next].first; i < batches[next].second; ++i)
        argv.push_back(items[i].file.string());
      ChildOptions options;
      options.wall_limit_s = timeout_s;
      options.log_file = scratch / ("check-" + std::to_string(next) + ".log");
      options.null_stdin = true;
      const Child c = startCommand(argv, options);
      running.push_back(c);
      batch_of[c.pid] = next++;
    }
    if (const std::optional<ChildEnd> end = waitAny(running, 0.05))
      read(*end);
  }
}

/// A scratch folder for the check's scenario files, removed with this object.
class ScratchDir {
 public:
  ScratchDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("armscye-sweep-check-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Checks the base alone, each axis value of the shard alone and every shard job; throws the
/// first rejection: the base's, else the first rejected job's, naming the first of its axis
/// values that is rejected on its own (else the combination).
void validateShard(const SweepSpec& spec, const YAML::Node& base, const std::vector<SweepJob>& jobs,
                   const SweepRunConfig& config, double timeout_s, SweepPlan& plan) {
  const auto t0 = Clock::now();
  ScratchDir scratch;
  std::vector<CheckItem> items;
  const auto add = [&](const std::string& name, const std::string& text) {
    const fs::path f = scratch.path() / name;
    std::ofstream(f) << text;
    items.push_back(CheckItem{f, false, false, {}, {}});
    return items.size() - 1;
  };
  SweepJob base_job;
  base_job.seed = spec.seed;
  const std::size_t base_item = add("base.yaml", emitYaml(jobScenario(spec, base, base_job)));
  std::map<std::pair<std::string, std::string>, std::size_t> value_item;
  for (const std::size_t j : plan.shard) {
    for (const auto& kv : jobs[j].params) {
      if (value_item.count(kv))
        continue;
      SweepJob one = base_job;
      one.params = {kv};
      value_item[kv] = add("value-" + std::to_string(value_item.size()) + ".yaml",
                           emitYaml(jobScenario(spec, base, one)));
    }
  }
  std::vector<std::size_t> job_item;
  for (const std::size_t j : plan.shard)
    job_item.push_back(add(jobs[j].id + ".yaml", plan.scenario_yaml[j]));

  const int workers =
      config.workers > 0 ? config.workers : static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  checkScenarios(config.episode, items, std::max(1, workers), timeout_s, scratch.path());
  plan.checked = items.size();
  plan.check_s = secondsSince(t0);
  std::set<std::string> seen;
  for (const auto& it : items)
    for (const auto& w : it.warnings)
      if (seen.insert(w).second)
        plan.warnings.push_back(w);

  const std::string who = spec.spec_path.string() + ": ";
  const auto why = [&](std::size_t i) {
    return stripScratchPath(items[i].error, items[i].file.string());
  };
  if (!items[base_item].valid)
    throw InputError(who + "base: " + spec.base_scenario.string() +
                     " (with the spec's fixed keys and seed) is rejected by the episode program: " +
                     why(base_item));
  for (std::size_t k = 0; k < plan.shard.size(); ++k) {
    if (items[job_item[k]].valid)
      continue;
    const SweepJob& job = jobs[plan.shard[k]];
    for (const auto& kv : job.params) {
      const std::size_t v = value_item.at(kv);
      if (!items[v].valid)
        throw InputError(who + "axis '" + kv.first + "', value '" + kv.second +
                         "': the job scenarios are rejected by the episode program: " + why(v));
    }
    throw InputError(
        who + describeJob(job) +
        ": this combination of values is rejected by the episode program: " + why(job_item[k]));
  }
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

// The folder's results*.jsonl files, sorted (results.jsonl, a merge or an unsharded run, first).
std::vector<fs::path> resultFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.rfind("results", 0) == 0 && e.path().extension() == ".jsonl")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<json> readSweepResults(const fs::path& dir) {
  const std::vector<fs::path> files = resultFiles(dir);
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

std::vector<json> readCurrentResults(const fs::path& dir, std::size_t* ignored) {
  std::ifstream in(dir / "sweep.json");
  const json m = in ? json::parse(in, nullptr, false) : json();
  if (ignored)
    *ignored = 0;
  if (!m.is_object() || !m.contains("inputs") || !m["inputs"].is_object())
    return readSweepResults(dir);  // a folder written before inputs were recorded: all count
  const json& want = m["inputs"];
  const std::vector<fs::path> files = resultFiles(dir);
  // Per job the first row on the current inputs; a stale row before it does not hide it.
  std::vector<json> out;
  std::set<std::string> seen;
  for (const auto& f : files) {
    for (auto& r : readResultsFile(f)) {
      const std::string id = r["job_id"].get<std::string>();
      const bool current =
          want.contains(id) && r.contains("inputs_hash") && r["inputs_hash"] == want[id];
      if (!current) {
        if (ignored)
          ++*ignored;
      } else if (seen.insert(id).second) {
        out.push_back(std::move(r));
      }
    }
  }
  return out;
}

void writeSweepManifest(const fs::path& dir, const SweepSpec& spec, std::size_t job_count,
                        const SweepPlan* plan, const std::vector<SweepJob>* jobs) {
  json m;
  m["format_version"] = 1;
  m["name"] = spec.name;
  m["spec"] = spec.spec_path.string();
  m["base_scenario"] = spec.base_scenario.string();
  m["seed_key"] = spec.seed_key;
  m["seed"] = spec.seed;
  m["seed_source"] = spec.seed_source;
  m["repeats"] = spec.repeats;
  m["jobs"] = job_count;
  json axes = json::array();
  for (const auto& a : spec.axes)
    axes.push_back({{"key", a.key}, {"values", a.values}, {"zip_group", a.zip_group}});
  m["axes"] = axes;
  if (plan && jobs && plan->inputs.size() == jobs->size()) {
    json inputs = json::object();
    for (std::size_t i = 0; i < jobs->size(); ++i)
      inputs[(*jobs)[i].id] = plan->inputs[i].hash;
    if (!plan->inputs.empty())
      m["program_hash"] = plan->inputs.front().program;
    m["inputs"] = inputs;
  }
  fs::create_directories(dir);
  writeAtomic(dir / "sweep.json", m.dump(2) + "\n");
}

SweepPlan planSweep(const SweepSpec& spec, const std::vector<SweepJob>& jobs,
                    const SweepRunConfig& config) {
  SweepPlan plan;
  const YAML::Node base = loadBaseScenario(spec);
  const std::string program = fileContentHash(config.episode);
  FileHashCache files;
  plan.scenario_yaml.reserve(jobs.size());
  plan.inputs.reserve(jobs.size());
  for (const auto& job : jobs) {
    const YAML::Node scenario = jobScenario(spec, base, job);
    plan.scenario_yaml.push_back(emitYaml(scenario));
    plan.inputs.push_back(jobInputs(plan.scenario_yaml.back(), scenario, program, files));
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (static_cast<int>(jobs[i].index % static_cast<std::size_t>(config.shard.count)) ==
        config.shard.index)
      plan.shard.push_back(i);
  }
  const double timeout_s =
      config.episode_timeout_s > 0.0 ? config.episode_timeout_s : spec.episode_timeout_s;
  validateShard(spec, base, jobs, config, timeout_s, plan);

  // Results already in the folder: current (same ID, same inputs), stale or of other jobs.
  std::map<std::string, std::size_t> index_of;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    index_of[jobs[i].id] = i;
  std::map<std::string, json> stale_inputs;  // job ID -> the inputs of one stale row
  const fs::path dir = fs::absolute(config.out_dir);
  std::vector<fs::path> result_files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.rfind("results", 0) == 0 && e.path().extension() == ".jsonl")
      result_files.push_back(e.path());
  }
  std::sort(result_files.begin(), result_files.end());
  for (const auto& f : result_files) {
    for (const auto& r : readResultsFile(f)) {
      const std::string id = r["job_id"].get<std::string>();
      const auto it = index_of.find(id);
      if (it == index_of.end()) {
        ++plan.foreign_rows;
        continue;
      }
      if (r.contains("inputs_hash") && r["inputs_hash"] == plan.inputs[it->second].hash)
        plan.finished.insert(id);
      else
        stale_inputs.emplace(id, r.contains("inputs") ? r["inputs"] : json());
    }
  }
  for (const std::size_t i : plan.shard) {
    const auto it = stale_inputs.find(jobs[i].id);
    if (it != stale_inputs.end() && !plan.finished.count(jobs[i].id))
      plan.stale.push_back(describeJob(jobs[i]) + ": " +
                           inputsDifference(it->second, plan.inputs[i]));
  }
  if (!plan.stale.empty() && !config.rerun_stale) {
    throw InputError(dir.string() + ": " + std::to_string(plan.stale.size()) +
                     " finished job(s) of this shard ran on other inputs, so their results are " +
                     "stale; first: " + plan.stale.front() +
                     ". Run again with --rerun-stale to run them anew (the stale rows stay in " +
                     "the files but no longer count), or give another --out");
  }
  return plan;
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

namespace {

void logPlan(const SweepPlan& plan, const SweepRunConfig& config) {
  if (!config.log)
    return;
  std::fprintf(config.log, "armscye-sweep: checked %zu scenarios with %s in %.2f s\n", plan.checked,
               config.episode.filename().c_str(), plan.check_s);
  for (const auto& w : plan.warnings)
    std::fprintf(config.log, "armscye-sweep: warning: %s\n", w.c_str());
  if (plan.foreign_rows)
    std::fprintf(config.log,
                 "armscye-sweep: note: %zu result rows belong to no job of this spec; they "
                 "are not counted\n",
                 plan.foreign_rows);
  if (!plan.stale.empty())
    std::fprintf(config.log, "armscye-sweep: running %zu stale job(s) again; first: %s\n",
                 plan.stale.size(), plan.stale.front().c_str());
}

/// A running sweep: its episodes in flight, the results file they append to and the progress
/// bar. runSweep owns the file descriptor and the signal handlers around it.
struct SweepLoop {
  const SweepSpec& spec;
  const std::vector<SweepJob>& jobs;
  const SweepRunConfig& config;
  const SweepPlan& plan;
  SweepRunStats& stats;
  Clock::time_point t0;
  fs::path dir;
  fs::path results_path;
  int results_fd = -1;
  double timeout_s = 0.0;
  std::vector<Child> running{};
  std::map<pid_t, std::size_t> job_of{};  // index into jobs
  std::size_t total = 0;
  std::size_t done = 0;
  Clock::time_point last_draw = Clock::now() - std::chrono::seconds(10);

  void draw(bool force);
  void start(std::size_t i);
  void finish(const ChildEnd& end);
  void run(std::deque<std::size_t>& pending, int workers);
};

void SweepLoop::draw(bool force) {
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
}

void SweepLoop::start(std::size_t i) {
  const SweepJob* job = &jobs[i];
  const fs::path job_dir = dir / "jobs" / job->id;
  fs::remove_all(job_dir);  // a killed earlier attempt's (or a stale run's) leftovers
  fs::create_directories(job_dir);
  std::ofstream(job_dir / "scenario.yaml") << plan.scenario_yaml[i];
  ChildOptions options;
  options.wall_limit_s = timeout_s;
  options.log_file = job_dir / "episode.log";
  options.null_stdin = true;
  // --no-geometry: a sweep of hundreds of episodes would write megabytes of cloth nodes each
  const Child c =
      startCommand({config.episode.string(), "--scenario", (job_dir / "scenario.yaml").string(),
                    "--out", job_dir.string(), "--render", spec.render, "--no-geometry"},
                   options);
  running.push_back(c);
  job_of[c.pid] = i;
}

void SweepLoop::finish(const ChildEnd& end) {
  const auto it = job_of.find(end.pid);
  const std::size_t i = it->second;
  const SweepJob* job = &jobs[i];
  job_of.erase(it);
  const double process_s = end.wall_s;
  const json line = outcome(*job, plan.inputs[i], config.shard, dir / "jobs" / job->id, end);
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
}

void SweepLoop::run(std::deque<std::size_t>& pending, int workers) {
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
}

}  // namespace

SweepRunStats runSweep(const SweepSpec& spec, const std::vector<SweepJob>& jobs,
                       const SweepRunConfig& config) {
  const auto t0 = Clock::now();
  SweepRunStats stats;
  // Everything is checked before the folder is touched: scenarios, inputs, stale results.
  const SweepPlan plan = planSweep(spec, jobs, config);
  logPlan(plan, config);
  const fs::path dir = fs::absolute(config.out_dir);
  fs::create_directories(dir / "jobs");
  writeSweepManifest(dir, spec, jobs.size(), &plan, &jobs);

  // Resume: jobs with a result on the same inputs are skipped.
  const fs::path results_path = dir / resultsFileName(config.shard);
  cutTornTail(results_path);
  std::deque<std::size_t> pending;  // indices into jobs
  for (const std::size_t i : plan.shard) {
    if (plan.finished.count(jobs[i].id))
      ++stats.skipped;
    else
      pending.push_back(i);
  }
  stats.rerun_stale = plan.stale.size();
  stats.jobs_in_shard = plan.shard.size();
  int workers =
      config.workers > 0 ? config.workers : static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  workers = std::max(1, workers);
  stats.workers = workers;
  const double timeout_s =
      config.episode_timeout_s > 0.0 ? config.episode_timeout_s : spec.episode_timeout_s;

  const int results_fd =
      ::open(results_path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (results_fd < 0)
    throw std::runtime_error(results_path.string() + ": cannot open: " + std::strerror(errno));

  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {};
  struct sigaction old_term {};
  g_stop = 0;
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);

  SweepLoop loop{spec, jobs, config, plan, stats, t0, dir, results_path};
  loop.results_fd = results_fd;
  loop.timeout_s = timeout_s;
  loop.total = plan.shard.size();
  loop.done = stats.skipped;
  try {
    loop.run(pending, workers);
  } catch (...) {
    killAll(loop.running);  // a failed write or start: no episode outlives the sweep
    ::close(results_fd);
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    throw;
  }
  ::close(results_fd);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  if (config.log && config.progress_bar) {
    loop.draw(true);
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
      rows = readCurrentResults(in);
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
