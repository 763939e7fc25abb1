// One child process, started, limited and ended the same way for every batch runner (experiment
// episodes and calibration candidates through runInChildren, sweep jobs through runSweep):
//   - started in its own process group, so a kill takes whatever the child started along;
//   - killed with its parent (PR_SET_PDEATHSIG), so a kill -9 of the runner leaves no child;
//   - waited for with a wall-time limit (SIGKILL to its group past it);
//   - on its end, its group is killed (stragglers it left) before it is reaped, while its zombie
//     still holds the group ID, so the kill cannot hit a recycled one;
//   - reported as how it ended: exit status, signal, timed out, fork-to-reap seconds.
// A child is either a callback (fork only: runs in a copy of the parent) or a command
// (fork + exec). Waiting polls the children it is given, never waitpid(-1): other children of
// the process keep their statuses.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/batch/job_labels.hpp"

namespace armscye {

struct ChildOptions {
  double wall_limit_s = 0.0;       ///< SIGKILL to its process group past this [s]; 0 = none
  std::filesystem::path log_file;  ///< its stdout and stderr (truncated); empty = the parent's
  bool null_stdin = false;         ///< stdin from /dev/null (a batch job never reads a terminal)
};

/// A started child. Its pid is also its process group ID.
struct Child {
  pid_t pid = -1;
  std::chrono::steady_clock::time_point start;  ///< just before the fork
  double wall_limit_s = 0.0;                    ///< 0 = none
  bool timed_out = false;                       ///< killed at the limit, not reaped yet
};

/// How a child ended.
struct ChildEnd {
  pid_t pid = -1;
  int exit_code = -1;      ///< its exit status; -1 when a signal ended it (or its status was lost)
  int signal = 0;          ///< the signal that ended it; 0 when it exited
  bool timed_out = false;  ///< the wall-time limit killed it (whatever status it then had)
  double wall_s = 0.0;     ///< fork to reap [s]

  /// Exited by itself with this status (not at the wall-time limit).
  bool exitedWith(int code) const { return !timed_out && signal == 0 && exit_code == code; }
};

/// Forks a child that runs `body` and exits with its return value (an exception from it: its
/// message on stderr and exit 1). stdout and stderr are flushed before the fork and at the end.
/// Throws std::runtime_error when the fork fails.
Child startChild(const std::function<int()>& body, const ChildOptions& options = {});

/// Forks a child that execs `argv[0]` (a path, not looked up on PATH) with `argv`; when the exec
/// fails it says so on its stderr and exits 127. Throws std::invalid_argument for an empty argv,
/// std::runtime_error when the fork fails.
Child startCommand(const std::vector<std::string>& argv, const ChildOptions& options = {});

/// Forks a child that runs `job` and leaves the string it returns in `result_file` (through a
/// temporary file and a rename: a half-written result never appears). An exception from `job` or
/// a failed write: the reason on stderr and exit 1.
Child startCallback(const std::function<std::string()>& job,
                    const std::filesystem::path& result_file, const ChildOptions& options = {});

/// The result a callback child left: the content of `result_file` when it exited 0 and the file
/// exists, else nullopt. Removes the file either way.
std::optional<std::string> takeResult(const ChildEnd& end,
                                      const std::filesystem::path& result_file);

/// Waits at most `max_wait_s` for one of `running` to end, enforcing their wall-time limits while
/// it waits. The child that ended has its group killed, is reaped, is removed from `running` and
/// is returned; nullopt when none ended in time (or `running` is empty).
std::optional<ChildEnd> waitAny(std::vector<Child>& running, double max_wait_s);

/// Waits for `child` to end (its wall-time limit applies) and reaps it.
ChildEnd waitChild(const Child& child);

/// Kills the group of every child of `running`, reaps them all and empties `running`; returns
/// their ends in the order of `running`.
std::vector<ChildEnd> killAll(std::vector<Child>& running);

/// The runner's label of a child that did not end cleanly (job_labels.hpp): kWallTimeout,
/// kBadScenario (exit 2), kSetupFailure (exit 3) or kCrashed (a signal, any other status); empty
/// when it exited 0: then its result decides (its own label, or kInvalidResult when unreadable).
std::string_view failureLabel(const ChildEnd& end);

}  // namespace armscye
