// armscye-sweep: ablation sweeps over scenario keys, run locally or as a Slurm array.
//   armscye-sweep run --spec SWEEP.yaml --out DIR [--workers N] [--shard I/N] [--episode PATH]
//                     [--timeout S] [--check] [--rerun-stale]
//   armscye-sweep summarize DIR [--out DIR/summary] [--success-label success]
//   armscye-sweep submit --spec SWEEP.yaml --out DIR --tasks N [--dry-run] [--partition P]
//                        [--time HH:MM:SS] [--cpus-per-task C] [--episode PATH]
//   armscye-sweep merge DIR [MORE_DIRS_OR_JSONL...]
// `run` and `submit` first check every job's scenario with the episode program (`--check`; exit 2
// on the first rejection, naming the axis and value); `run --check` stops there. `run` on an
// existing DIR resumes: a job is finished when a result with its ID *and* its inputs (resolved
// scenario, the files it names, the episode program) is there; results on other inputs are stale
// and refused (exit 2, saying what changed) unless --rerun-stale. Under a Slurm array job, `run`
// without --shard takes its slice from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT. Bad input
// exits with status 2; an interrupted run (SIGINT/SIGTERM) exits with 130. A job's label is its
// episode's, or the runner's (engine/batch/job_labels.hpp): crashed, wall_timeout, bad_scenario
// (exit 2), setup_failure (exit 3), invalid_result.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/batch/sweep_runner.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/sweep_spec.hpp"
#include "engine/io/sweep_summary.hpp"
#ifdef ARMSCYE_WITH_REPORT
#include "engine/report/sweep_heatmaps.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using namespace armscye;

/// --episode, else armscye-dress in this program's own folder (an installation's bin/), else
/// that of this build (../experiments/ from this program's folder), else armscye-dress on PATH.
fs::path resolveEpisode(const std::string& option) {
  if (!option.empty()) {
    fs::path p = findExecutable(option);
    if (p.empty())
      throw InputError("--episode: '" + option + "' is not an executable program");
    return p;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& sibling :
         {self.parent_path() / "armscye-dress",
          self.parent_path().parent_path() / "experiments" / "armscye-dress"}) {
      if (::access(sibling.c_str(), X_OK) == 0 && fs::is_regular_file(sibling))
        return sibling;
    }
  }
  fs::path on_path = findExecutable("armscye-dress");
  if (on_path.empty())
    throw InputError(
        "episode program armscye-dress not found (next to this build or on PATH); "
        "name it with --episode");
  return on_path;
}

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v)
    return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end)
    throw InputError(std::string("environment ") + name + ": expected an integer, got '" + v + "'");
  return static_cast<int>(x);
}

/// --shard, else the Slurm array task's slice, else everything.
Shard chooseShard(const std::string& option) {
  if (!option.empty())
    return parseShard(option);
  const int id = envInt("SLURM_ARRAY_TASK_ID", -1);
  if (id < 0)
    return {};
  const int count = envInt("SLURM_ARRAY_TASK_COUNT", -1);
  const int min = envInt("SLURM_ARRAY_TASK_MIN", 0);
  if (count < 1 || id - min < 0 || id - min >= count)
    throw InputError("Slurm array: SLURM_ARRAY_TASK_ID " + std::to_string(id) +
                     " does not fit SLURM_ARRAY_TASK_MIN " + std::to_string(min) +
                     " and SLURM_ARRAY_TASK_COUNT " + std::to_string(count));
  return {id - min, count};
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (const char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Where the jobs' seeds come from, said once: a spec seed that replaces the base's own is never
/// silent.
void printSeed(const SweepSpec& spec) {
  std::string from = spec.seed_source == "spec"   ? "the spec's seed"
                     : spec.seed_source == "base" ? "the base scenario's " + spec.seed_key
                                                  : "no seed in spec or base: 1";
  if (spec.seed_source == "spec" && spec.base_seed && *spec.base_seed != spec.seed)
    from +=
        ", replacing the base scenario's " + spec.seed_key + " " + std::to_string(*spec.base_seed);
  std::fprintf(stderr, "armscye-sweep: seeds %lld + repeat (%s)\n",
               static_cast<long long>(spec.seed), from.c_str());
}

int runCommand(const std::string& spec_path, const std::string& out, int workers,
               const std::string& shard_text, const std::string& episode, double timeout_s,
               bool check_only, bool rerun_stale) {
  const SweepSpec spec = loadSweepSpec(spec_path);
  const std::vector<SweepJob> jobs = expandJobs(spec);
  SweepRunConfig config;
  config.out_dir = out;
  config.episode = resolveEpisode(episode);
  config.shard = chooseShard(shard_text);
  config.workers = workers > 0 ? workers : envInt("SLURM_CPUS_PER_TASK", 0);
  config.episode_timeout_s = timeout_s;
  config.progress_bar = ::isatty(2) != 0;
  config.rerun_stale = rerun_stale;
  std::fprintf(stderr, "armscye-sweep: %s: %zu jobs, shard %d/%d -> %s\n", spec.name.c_str(),
               jobs.size(), config.shard.index, config.shard.count, out.c_str());
  printSeed(spec);
  if (check_only) {
    const SweepPlan plan = planSweep(spec, jobs, config);
    std::printf(
        "checked %zu scenarios with %s in %.2f s: %zu jobs in shard valid; %zu finished, %zu "
        "stale, %zu to run\n",
        plan.checked, config.episode.c_str(), plan.check_s, plan.shard.size(), plan.finished.size(),
        plan.stale.size(), plan.shard.size() - plan.finished.size());
    for (const auto& s : plan.stale)
      std::printf("stale: %s\n", s.c_str());
    for (const auto& w : plan.warnings)
      std::printf("warning: %s\n", w.c_str());
    return 0;
  }
  const SweepRunStats st = runSweep(spec, jobs, config);

  // Timing line: the overhead is what the sweep adds beyond the episodes' own wall time
  // (scenario writing, fork/exec, program start-up, result reading, append + fsync, idle slots).
  const double ran = static_cast<double>(st.ran);
  std::string counts;
  for (const auto& [l, n] : st.labels)
    counts += " " + l + "=" + std::to_string(n);
  std::fprintf(stderr,
               "armscye-sweep: ran %zu, skipped %zu (finished before), of %zu in shard;%s\n",
               st.ran, st.skipped, st.jobs_in_shard, counts.c_str());
  if (st.ran) {
    std::fprintf(stderr, "armscye-sweep: timing workers %d wall_s %.3f jobs_per_s %.3f", st.workers,
                 st.wall_s, ran / st.wall_s);
    // Overheads only from episodes that reported their own wall time (finished ones).
    if (st.timed) {
      const double timed = static_cast<double>(st.timed);
      std::fprintf(stderr, " episode_mean_s %.4f process_overhead_ms %.2f",
                   st.episode_sum_s / timed,
                   1e3 * (st.timed_process_sum_s - st.episode_sum_s) / timed);
    }
    if (st.timed == st.ran)
      std::fprintf(stderr, " slot_overhead_ms %.2f",
                   1e3 * (st.wall_s * st.workers - st.episode_sum_s) / ran);
    std::fprintf(stderr, "\n");
  }
  if (st.interrupted) {
    std::fprintf(stderr, "armscye-sweep: interrupted; run again to resume\n");
    return 130;
  }
  return 0;
}

int summarizeCommand(const std::string& dir, std::string out, const std::string& success_label) {
  if (!fs::is_directory(dir))
    throw InputError(dir + ": not a sweep folder");
  std::size_t ignored = 0;
  const auto results = readCurrentResults(dir, &ignored);
  if (ignored)
    std::printf(
        "ignored %zu result rows that do not match the sweep's current jobs and inputs "
        "(sweep.json): stale or of another spec\n",
        ignored);
  if (results.empty())
    throw InputError(dir + ": no finished jobs (results*.jsonl) on the sweep's current inputs");
  const auto axes = sweepAxes(dir, results);
  const SweepSummary s = summarizeResults(results, axes, success_label);
  if (out.empty())
    out = (fs::path(dir) / "summary").string();
  auto files = writeSummaryCsv(s, out);
  files.push_back(writeJobsCsv(results, fs::path(out) / "jobs.csv"));
#ifdef ARMSCYE_WITH_REPORT
  for (auto& f : writeSweepHeatMaps(s, out))
    files.push_back(f);
#endif
  const WilsonInterval w = wilsonInterval(s.overall.successes, s.overall.n);
  std::printf("jobs %zu  %s %zu  rate %.3f  95%% [%.3f, %.3f]\n", s.overall.n,
              success_label.c_str(), s.overall.successes, s.overall.successRate(), w.low, w.high);
  for (const auto& t : s.per_axis) {
    std::printf("%s\n", t.keys[0].c_str());
    for (const auto& c : t.cells) {
      const WilsonInterval wi = wilsonInterval(c.successes, c.n);
      std::printf("  %-24s n %5zu  rate %.3f  95%% [%.3f, %.3f]\n", c.values[0].c_str(), c.n,
                  c.successRate(), wi.low, wi.high);
    }
  }
  std::printf("wrote %zu tables and heat maps to %s\n", files.size(), out.c_str());
  return 0;
}

int submitCommand(const std::string& spec_path, const std::string& out, int tasks, bool dry_run,
                  const std::string& partition, const std::string& time_limit, int cpus,
                  const std::string& episode, bool rerun_stale) {
  const SweepSpec spec = loadSweepSpec(spec_path);
  const std::vector<SweepJob> jobs = expandJobs(spec);
  const std::size_t n_jobs = jobs.size();
  if (tasks < 1)
    throw InputError("--tasks: expected a positive number");
  const fs::path dir = fs::absolute(out);
  const fs::path ep = resolveEpisode(episode);
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw std::runtime_error("cannot resolve this program's path (/proc/self/exe)");
  // Every job is checked before an array is submitted: a bad axis wastes no allocation.
  printSeed(spec);
  SweepRunConfig config;
  config.out_dir = dir;
  config.episode = ep;
  config.workers = cpus;
  config.rerun_stale = rerun_stale;
  const SweepPlan plan = planSweep(spec, jobs, config);
  std::printf("checked %zu scenarios with %s: %zu jobs valid, %zu finished, %zu stale\n",
              plan.checked, ep.filename().c_str(), n_jobs, plan.finished.size(), plan.stale.size());
  fs::create_directories(dir / "slurm");
  writeSweepManifest(dir, spec, n_jobs, &plan, &jobs);

  std::string script = "#!/bin/bash\n";
  script += "#SBATCH --job-name=armscye-sweep-" + fileSafeKey(spec.name) + "\n";
  script += "#SBATCH --array=0-" + std::to_string(tasks - 1) + "\n";
  script += "#SBATCH --cpus-per-task=" + std::to_string(cpus) + "\n";
  script += "#SBATCH --output=" + (dir / "slurm" / "%A_%a.out").string() + "\n";
  if (!partition.empty())
    script += "#SBATCH --partition=" + partition + "\n";
  if (!time_limit.empty())
    script += "#SBATCH --time=" + time_limit + "\n";
  script += "# " + std::to_string(n_jobs) + " jobs in " + std::to_string(tasks) +
            " array tasks; each task runs its slice (SLURM_ARRAY_TASK_ID of "
            "SLURM_ARRAY_TASK_COUNT)\n";
  script +=
      "# with --cpus-per-task workers. Afterwards: armscye-sweep merge " + dir.string() + "\n";
  script += "exec " + shellQuote(self.string()) + " run --spec " +
            shellQuote(spec.spec_path.string()) + " --out " + shellQuote(dir.string()) +
            " --episode " + shellQuote(ep.string()) + " --jobs " + std::to_string(cpus) +
            (rerun_stale ? " --rerun-stale" : "") + "\n";
  const fs::path script_path = dir / "sweep.sbatch";
  writeFileAtomic(script_path.string(), script);
  fs::permissions(script_path, fs::perms::owner_exec, fs::perm_options::add);
  std::printf("wrote %s (%zu jobs, %d tasks)\n", script_path.c_str(), n_jobs, tasks);
  if (dry_run)
    return 0;

  if (findExecutable("sbatch").empty())
    throw std::runtime_error(
        "sbatch not found on PATH (Slurm's client commands); the script is "
        "written, submit it by hand or use --dry-run");
  const std::string cmd = "sbatch --parsable " + shellQuote(script_path.string());
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe)
    throw std::runtime_error("cannot run sbatch");
  std::string answer;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe))
    answer += buf;
  const int st = pclose(pipe);
  if (st != 0)
    throw std::runtime_error("sbatch failed (status " + std::to_string(st) + "): " + answer);
  while (!answer.empty() && (answer.back() == '\n' || answer.back() == '\r'))
    answer.pop_back();
  std::printf("submitted array job %s; when it is done: armscye-sweep merge %s\n", answer.c_str(),
              dir.c_str());
  return 0;
}

int mergeCommand(const std::string& dir, const std::vector<std::string>& more) {
  if (!fs::is_directory(dir))
    throw InputError(dir + ": not a sweep folder");
  std::vector<fs::path> inputs = {dir};
  for (const auto& m : more)
    inputs.emplace_back(m);
  const std::size_t n = mergeResults(inputs, fs::path(dir) / "results.jsonl");
  std::string of;
  std::ifstream in(fs::path(dir) / "sweep.json");
  if (in) {
    const auto m = nlohmann::json::parse(in, nullptr, false);
    if (!m.is_discarded() && m.contains("jobs"))
      of = " of " + m["jobs"].dump();
  }
  std::printf("merged %zu%s jobs into %s\n", n, of.c_str(),
              (fs::path(dir) / "results.jsonl").c_str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Ablation sweeps of dressing episodes: run, summarize, submit (Slurm), merge",
               "armscye-sweep"};
  app.require_subcommand(1);

  std::string spec, out, shard, episode, dir, summary_out, success_label = "success";
  std::string partition, time_limit;
  int workers = 0, tasks = 0, cpus = 1;
  double timeout_s = 0.0;
  bool dry_run = false, check_only = false, rerun_stale = false;
  std::vector<std::string> more;

  CLI::App* run = app.add_subcommand("run", "run (or resume) a sweep locally");
  run->add_option("--spec", spec, "sweep spec (YAML)")->required();
  run->add_option("--out", out, "output folder")->required();
  addJobsOption(*run, workers, "worker processes (default: the machine's cores)", "armscye-sweep")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--shard", shard, "run slice I/N of the jobs (default: Slurm array or all)");
  run->add_option("--episode", episode, "episode program (default: armscye-dress)");
  run->add_option("--timeout", timeout_s, "episode wall-time limit [s] (default: the spec's)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--check", check_only,
                "check every job's scenario and the folder's results, run nothing, write nothing");
  run->add_flag("--rerun-stale", rerun_stale,
                "run again the jobs whose results were recorded on other inputs");

  CLI::App* summarize = app.add_subcommand("summarize", "CSV tables of a sweep's results");
  summarize->add_option("dir", dir, "sweep folder")->required();
  summarize->add_option("--out", summary_out, "table folder (default: DIR/summary)");
  summarize->add_option("--success-label", success_label, "label counted as success");

  CLI::App* submit = app.add_subcommand("submit", "write (and submit) a Slurm array script");
  submit->add_option("--spec", spec, "sweep spec (YAML)")->required();
  submit->add_option("--out", out, "output folder (shared by all tasks)")->required();
  submit->add_option("--tasks", tasks, "array tasks")->required();
  submit->add_flag("--dry-run", dry_run, "write the script only");
  submit->add_option("--partition", partition, "Slurm partition");
  submit->add_option("--time", time_limit, "Slurm time limit per task (e.g. 02:00:00)");
  submit->add_option("--cpus-per-task", cpus, "CPUs (= workers) per task")
      ->check(CLI::PositiveNumber);
  submit->add_option("--episode", episode, "episode program (default: armscye-dress)");
  submit->add_flag("--rerun-stale", rerun_stale,
                   "the tasks run again the jobs whose results were recorded on other inputs");

  CLI::App* merge = app.add_subcommand("merge", "merge shard results into DIR/results.jsonl");
  merge->add_option("dir", dir, "sweep folder")->required();
  merge->add_option("more", more, "more folders or results files to merge in");

  return runCli(app, argc, argv, [&]() -> int {
    if (*run)
      return runCommand(spec, out, workers, shard, episode, timeout_s, check_only, rerun_stale);
    if (*summarize)
      return summarizeCommand(dir, summary_out, success_label);
    if (*submit)
      return submitCommand(spec, out, tasks, dry_run, partition, time_limit, cpus, episode,
                           rerun_stale);
    return mergeCommand(dir, more);
  });
}
