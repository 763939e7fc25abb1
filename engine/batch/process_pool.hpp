// Episodes side by side: each job runs in a forked child process (its own address space, so a
// crash or a Bullet blow-up in one episode cannot touch another), at most `workers` at once.
// A job returns a string (e.g. a JSON line); the parent collects them in job order. A child
// that crashes, is killed or exceeds the wall-time limit yields nullopt for its job.
// Deterministic: every job's result depends only on its index, never on scheduling.
// The children are child_process.hpp's: own process group, killed with the parent, the wall-time
// limit kills the whole group.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/batch/child_process.hpp"

namespace armscye {

struct ProcessPoolConfig {
  int workers = 0;            ///< concurrent children; 0 = the machine's cores
  double wall_limit_s = 0.0;  ///< per job; 0 = none
  std::string scratch_dir;    ///< where children leave their results; empty = temp folder
};

/// One job's outcome: its result and how its child ended.
struct ChildJob {
  std::optional<std::string> result;  ///< the job's string; nullopt unless its child exited 0
  ChildEnd end;

  /// The runner's label (job_labels.hpp) when the job has no result: kWallTimeout, kCrashed
  /// (an exception in the job exits 1), or kInvalidResult; empty when it has one.
  std::string_view failureLabel() const;
};

/// Runs job(i) for i in [0, n) in child processes. The callback runs in the child; the optional
/// `done(i, result)` runs in the parent as each job finishes (progress lines). Throws
/// std::invalid_argument for n < 0, std::runtime_error when a child cannot be started (the
/// children already running are killed first).
std::vector<std::optional<std::string>> runInChildren(
    int n, const std::function<std::string(int)>& job, const ProcessPoolConfig& config = {},
    const std::function<void(int, const std::optional<std::string>&)>& done = {});

/// runInChildren with how each child ended (a crash, a wall-time kill, an exit status).
std::vector<ChildJob> runJobsInChildren(int n, const std::function<std::string(int)>& job,
                                        const ProcessPoolConfig& config = {},
                                        const std::function<void(int, const ChildJob&)>& done = {});

}  // namespace armscye
