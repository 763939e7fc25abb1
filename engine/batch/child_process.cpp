#include "engine/batch/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace armscye {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// How often waitAny looks at its children: short against an episode, long against a syscall.
constexpr auto kPoll = std::chrono::milliseconds(2);

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A stop signal the parent catches goes back to its default in the child (as an exec would do);
/// one the parent ignores stays ignored.
void defaultIfCaught(int sig) {
  struct sigaction old {};
  if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler != SIG_IGN)
    ::signal(sig, SIG_DFL);
}

/// The first steps of every child, right after the fork.
void setUpChild(pid_t parent, const std::string& log_file, bool null_stdin) {
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent)
    ::_exit(127);  // the parent died before the line above: nobody waits for this child
  defaultIfCaught(SIGINT);
  defaultIfCaught(SIGTERM);
  if (!log_file.empty()) {
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
  }
  if (null_stdin) {
    const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      ::dup2(fd, 0);
      ::close(fd);
    }
  }
}

ChildEnd endOf(const Child& c, int status) {
  ChildEnd e;
  e.pid = c.pid;
  e.timed_out = c.timed_out;
  e.wall_s = secondsSince(c.start);
  if (WIFSIGNALED(status)) {
    e.signal = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    e.exit_code = WEXITSTATUS(status);
  }
  return e;
}

/// Reaps a child known to have ended (or killed), retrying when a signal interrupts the wait.
/// nullopt when its status is lost (SIGCHLD ignored, or reaped by someone else).
std::optional<int> reap(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      return std::nullopt;
  }
  return status;
}

ChildEnd lostEnd(const Child& c) {
  ChildEnd e;
  e.pid = c.pid;
  e.timed_out = c.timed_out;
  e.wall_s = secondsSince(c.start);
  return e;  // exit_code -1, signal 0: counted as crashed
}

}  // namespace

Child startChild(const std::function<int()>& body, const ChildOptions& options) {
  const std::string log_file = options.log_file.string();
  // Buffered output would be written twice: once by the parent, once by the child's exit.
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  Child c;
  c.wall_limit_s = options.wall_limit_s;
  c.start = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0)
    throw std::runtime_error(std::string("cannot start a child process: fork failed: ") +
                             std::strerror(errno));
  if (pid == 0) {
    setUpChild(parent, log_file, options.null_stdin);
    int rc = 1;
    try {
      rc = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child process %d failed: %s\n", static_cast<int>(::getpid()), e.what());
    } catch (...) {
      std::fprintf(stderr, "child process %d failed: an unknown exception\n",
                   static_cast<int>(::getpid()));
    }
    std::fflush(nullptr);
    ::_exit(rc);
  }
  ::setpgid(pid, pid);  // also from the parent: a kill right after the fork finds the group
  c.pid = pid;
  return c;
}

Child startCommand(const std::vector<std::string>& argv, const ChildOptions& options) {
  if (argv.empty() || argv.front().empty())
    throw std::invalid_argument("startCommand: no program to run (empty argv)");
  // Everything the child needs is built before the fork: it only execs.
  std::vector<std::string> args = argv;
  std::vector<char*> ptrs;
  ptrs.reserve(args.size() + 1);
  for (auto& a : args)
    ptrs.push_back(a.data());
  ptrs.push_back(nullptr);
  const std::string failed = "exec of " + argv.front() + " failed: ";
  return startChild(
      [&]() -> int {
        ::execv(ptrs[0], ptrs.data());
        const char* why = std::strerror(errno);
        [[maybe_unused]] auto w = ::write(2, failed.data(), failed.size());
        w = ::write(2, why, std::strlen(why));
        w = ::write(2, "\n", 1);
        ::_exit(127);
      },
      options);
}

Child startCallback(const std::function<std::string()>& job, const fs::path& result_file,
                    const ChildOptions& options) {
  return startChild(
      [&]() -> int {
        const std::string out = job();
        const fs::path tmp = result_file.string() + ".tmp";
        {
          std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
          f << out;
          f.flush();
          if (!f) {
            std::fprintf(stderr, "%s: cannot write the job's result\n", tmp.c_str());
            return 1;
          }
        }
        std::error_code ec;
        fs::rename(tmp, result_file, ec);
        if (ec) {
          std::fprintf(stderr, "%s: cannot write the job's result: %s\n", result_file.c_str(),
                       ec.message().c_str());
          return 1;
        }
        return 0;
      },
      options);
}

std::optional<std::string> takeResult(const ChildEnd& end, const fs::path& result_file) {
  std::optional<std::string> r;
  if (end.exitedWith(0)) {
    std::ifstream f(result_file, std::ios::binary);
    if (f) {
      std::stringstream ss;
      ss << f.rdbuf();
      r = ss.str();
    }
  }
  std::error_code ec;
  fs::remove(result_file, ec);
  fs::remove(result_file.string() + ".tmp", ec);  // a child killed mid-write
  return r;
}

std::optional<ChildEnd> waitAny(std::vector<Child>& running, double max_wait_s) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::max(0.0, max_wait_s)));
  while (!running.empty()) {
    for (auto it = running.begin(); it != running.end(); ++it) {
      // WNOWAIT: the ended child stays a zombie, so its group ID is not reused while the
      // stragglers it left in that group are killed.
      siginfo_t info{};
      const int rc =
          ::waitid(P_PID, static_cast<id_t>(it->pid), &info, WEXITED | WNOHANG | WNOWAIT);
      if (rc < 0 && errno == EINTR)
        continue;
      if (rc == 0 && info.si_pid == 0)
        continue;  // still running
      const Child c = *it;
      running.erase(it);
      if (rc < 0)
        return lostEnd(c);
      ::kill(-c.pid, SIGKILL);
      const std::optional<int> status = reap(c.pid);
      return status ? endOf(c, *status) : lostEnd(c);
    }
    // None ended: enforce the wall-time limits, then look again shortly.
    for (auto& c : running) {
      if (!c.timed_out && c.wall_limit_s > 0.0 && secondsSince(c.start) > c.wall_limit_s) {
        c.timed_out = true;
        ::kill(-c.pid, SIGKILL);
      }
    }
    const auto now = Clock::now();
    if (now >= deadline)
      break;
    std::this_thread::sleep_for(std::min<Clock::duration>(kPoll, deadline - now));
  }
  return std::nullopt;
}

ChildEnd waitChild(const Child& child) {
  std::vector<Child> one = {child};
  while (true) {
    if (auto end = waitAny(one, 3600.0))
      return *end;
  }
}

std::vector<ChildEnd> killAll(std::vector<Child>& running) {
  for (const auto& c : running) {
    ::kill(-c.pid, SIGKILL);
    ::kill(c.pid, SIGKILL);  // in case it left its group
  }
  std::vector<ChildEnd> ends;
  ends.reserve(running.size());
  for (const auto& c : running) {
    const std::optional<int> status = reap(c.pid);
    ends.push_back(status ? endOf(c, *status) : lostEnd(c));
  }
  running.clear();
  return ends;
}

std::string_view failureLabel(const ChildEnd& end) {
  if (end.timed_out)
    return job_label::kWallTimeout;
  if (end.signal != 0)
    return job_label::kCrashed;
  switch (end.exit_code) {
    case 0:
      return {};
    case job_label::kExitBadInput:
      return job_label::kBadScenario;
    case job_label::kExitSetupFailure:
      return job_label::kSetupFailure;
    default:
      return job_label::kCrashed;
  }
}

}  // namespace armscye
