// Episodes side by side: each job runs in a forked child process (its own address space, so a
// crash or a Bullet blow-up in one episode cannot touch another), at most `workers` at once.
// A job returns a string (e.g. a JSON line); the parent collects them in job order. A child
// that crashes, is killed or exceeds the wall-time limit yields nullopt for its job.
// Deterministic: every job's result depends only on its index, never on scheduling.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace armscye {

struct ProcessPoolConfig {
  int workers = 0;            ///< concurrent children; 0 = the machine's cores
  double wall_limit_s = 0.0;  ///< per job; 0 = none
  std::string scratch_dir;    ///< where children leave their results; empty = temp folder
};

/// Runs job(i) for i in [0, n) in child processes. The callback runs in the child; the optional
/// `done(i, result)` runs in the parent as each job finishes (progress lines).
std::vector<std::optional<std::string>> runInChildren(
    int n, const std::function<std::string(int)>& job, const ProcessPoolConfig& config = {},
    const std::function<void(int, const std::optional<std::string>&)>& done = {});

}  // namespace armscye
