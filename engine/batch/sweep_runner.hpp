// Runs a sweep's jobs as separate episode processes: a pool of N workers (fork/exec), each
// episode in its own process group with a wall-time limit, so a crash or a hang becomes that
// job's outcome and the sweep goes on. Every finished job appends one JSON line to the results
// file (write + fsync), so a killed sweep loses at most the jobs that were running; running the
// same sweep into the same folder resumes: finished jobs are skipped, a torn last line is cut.
//
// Before anything launches, every job's scenario goes through the episode program's check
// (`EPISODE --check S1.yaml S2.yaml ...`: one JSON line per file, {"scenario", "valid",
// "error"}; armscye-dress parses each and loads the files it names), so a typo'd axis key or a
// broken policy file stops the sweep with exit 2 and the axis named, not a folder of
// bad_scenario rows. A job's result is matched on its ID (the parameters) *and* its inputs
// (engine/io/job_inputs.hpp: the resolved scenario, the files it names, the episode program):
// results recorded on other inputs are stale and the run refuses them (exit 2, saying what
// changed) unless told to run those jobs again; readers count only rows whose inputs match
// sweep.json.
//
// Folder layout (DIR):
//   sweep.json                       axes, values, job count, each job's inputs hash
//   results.jsonl                    one line per finished job (shard I/N of N > 1:
//                                    results.shard-I-of-N.jsonl; merge combines them)
//   jobs/<id>/scenario.yaml          the episode's scenario
//   jobs/<id>/episode.log            its stdout and stderr
//   jobs/<id>/results.json, ...      what the episode wrote
//
// Labels: the episode's own label (exit 0 and a results.json with a label), or one of the
// runner's (engine/batch/job_labels.hpp, shared with the experiments):
//   crashed         killed by a signal, or exited with a code other than 0, 2 and 3
//   wall_timeout    ran past the wall-time limit (its process group got SIGKILL)
//   bad_scenario    exit 2 (the episode rejected the scenario; see episode.log)
//   setup_failure   exit 3 (the scenario is valid but cannot be built: placement, reach, mesh)
//   invalid_result  exit 0 without a readable results.json label
// The episodes are child_process.hpp's children: own process group, killed with the sweep.
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/job_inputs.hpp"
#include "engine/io/sweep_spec.hpp"

namespace armscye {

struct SweepRunConfig {
  std::filesystem::path out_dir;
  std::filesystem::path
      episode;      ///< run as `EPISODE --scenario S --out D --render R --no-geometry`
  int workers = 0;  ///< worker processes; 0: the machine's online cores
  double episode_timeout_s = 0.0;  ///< 0: the spec's episode_timeout_s
  Shard shard;
  bool progress_bar = false;  ///< true: a redrawn bar (terminal); false: one line per job
  std::FILE* log = stderr;    ///< progress and the final line
  bool rerun_stale = false;   ///< run jobs whose recorded results have other inputs again
};

/// What planSweep found before launching anything.
struct SweepPlan {
  std::vector<std::string> scenario_yaml;  ///< per job of `jobs` (expansion order)
  std::vector<JobInputs> inputs;           ///< per job of `jobs`
  std::vector<std::size_t> shard;          ///< indices of this shard's jobs
  std::set<std::string> finished;          ///< shard job IDs with a result on the same inputs
  std::vector<std::string> stale;          ///< shard jobs with only stale results, described
  std::size_t foreign_rows = 0;            ///< result rows of no job of this spec (ignored)
  std::size_t checked = 0;                 ///< scenarios the episode program checked
  double check_s = 0.0;                    ///< wall time of the checks [s]
  std::vector<std::string> warnings;       ///< the check's warnings (garment sizes), each once
};

struct SweepRunStats {
  std::size_t jobs_in_shard = 0;
  std::size_t rerun_stale = 0;  ///< of `ran`: jobs whose earlier results were stale
  std::size_t skipped = 0;      ///< finished before (resume)
  std::size_t ran = 0;
  std::map<std::string, std::size_t> labels;  ///< outcome counts of the jobs run now
  int workers = 0;
  double wall_s = 0.0;               ///< the whole run
  std::size_t timed = 0;             ///< jobs whose episode reported its wall_time_s
  double episode_sum_s = 0.0;        ///< sum of those episodes' own wall_time_s
  double timed_process_sum_s = 0.0;  ///< sum of those jobs' fork-to-reap times
  double process_sum_s = 0.0;        ///< sum of fork-to-reap times of all jobs run
  bool interrupted = false;          ///< stopped by SIGINT/SIGTERM
};

/// Results file name of a shard: results.jsonl, or results.shard-I-of-N.jsonl when N > 1.
std::string resultsFileName(const Shard& shard);

/// Parsed lines of a results file; a last line without its newline or that does not parse (torn
/// by a kill) is left out, as is any other line that does not parse (counted in `bad_lines`).
std::vector<nlohmann::json> readResultsFile(const std::filesystem::path& path,
                                            std::size_t* bad_lines = nullptr);

/// Results of every results*.jsonl in `dir` (sorted by file name), first line of each job ID
/// kept.
std::vector<nlohmann::json> readSweepResults(const std::filesystem::path& dir);

/// Results of every results*.jsonl in `dir` that are current: when DIR/sweep.json records the
/// jobs' inputs, only rows whose job ID and inputs hash match it (stale rows and rows of jobs
/// the spec no longer has are left out; `ignored` counts them).
std::vector<nlohmann::json> readCurrentResults(const std::filesystem::path& dir,
                                               std::size_t* ignored = nullptr);

/// Writes DIR/sweep.json (name, spec path, base scenario, seed and its source, axes and values,
/// job count and, with `plan`, the episode program and each job's inputs hash).
void writeSweepManifest(const std::filesystem::path& dir, const SweepSpec& spec,
                        std::size_t job_count, const SweepPlan* plan = nullptr,
                        const std::vector<SweepJob>* jobs = nullptr);

/// Emits every job's scenario, hashes its inputs, checks the shard's scenarios (and, to name
/// the culprit, the base alone and each axis value alone) with `config.episode --check`, and
/// compares the inputs with the results already in config.out_dir (read only: nothing is
/// written). Throws InputError on the first scenario the episode program rejects (naming the
/// axis and value) and, unless config.rerun_stale, when a shard job has only stale results.
SweepPlan planSweep(const SweepSpec& spec, const std::vector<SweepJob>& jobs,
                    const SweepRunConfig& config);

/// Plans (planSweep), then runs the shard's jobs not yet finished on the same inputs in
/// `config.out_dir`. Throws std::runtime_error when the folder cannot be written or the episode
/// program cannot be started at all.
SweepRunStats runSweep(const SweepSpec& spec, const std::vector<SweepJob>& jobs,
                       const SweepRunConfig& config);

/// Merges the results of `inputs` (folders: their results*.jsonl; or .jsonl files) into
/// `out_file`, one line per job ID (first seen wins), sorted by job index then ID; written
/// through a temporary file. Returns the number of jobs written.
std::size_t mergeResults(const std::vector<std::filesystem::path>& inputs,
                         const std::filesystem::path& out_file);

/// The executable an argument names: a path (must be executable), or a bare name on PATH.
/// Empty when not found.
std::filesystem::path findExecutable(const std::string& name_or_path);

}  // namespace armscye
