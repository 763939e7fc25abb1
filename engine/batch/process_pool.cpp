#include "engine/batch/process_pool.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace armscye {

std::vector<std::optional<std::string>> runInChildren(
    int n, const std::function<std::string(int)>& job, const ProcessPoolConfig& config,
    const std::function<void(int, const std::optional<std::string>&)>& done) {
  namespace fs = std::filesystem;
  const int workers = config.workers > 0
                          ? config.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const fs::path dir = config.scratch_dir.empty() ? fs::temp_directory_path() /
                                                        ("armscye-pool-" + std::to_string(getpid()))
                                                  : fs::path(config.scratch_dir);
  fs::create_directories(dir);
  const auto file = [&](int i) { return dir / ("job-" + std::to_string(i) + ".out"); };

  std::vector<std::optional<std::string>> results(static_cast<std::size_t>(n));
  struct Running {
    int job;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Running> running;
  int next = 0;
  std::fflush(stdout);
  std::fflush(stderr);
  while (next < n || !running.empty()) {
    while (next < n && static_cast<int>(running.size()) < workers) {
      const pid_t pid = fork();
      if (pid < 0)
        throw std::runtime_error("runInChildren: fork failed");
      if (pid == 0) {
        int rc = 0;
        try {
          const std::string out = job(next);
          const fs::path tmp = file(next).string() + ".tmp";
          {
            std::ofstream f(tmp, std::ios::binary);
            f << out;
            if (!f)
              rc = 3;
          }
          if (rc == 0)
            fs::rename(tmp, file(next));
        } catch (const std::exception& e) {
          std::fprintf(stderr, "job %d failed: %s\n", next, e.what());
          rc = 4;
        }
        std::fflush(stdout);
        std::fflush(stderr);
        _exit(rc);
      }
      running[pid] = {next, std::chrono::steady_clock::now()};
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0) {
      // nobody finished: enforce the wall-time limit, then wait a little
      if (config.wall_limit_s > 0.0) {
        const auto now = std::chrono::steady_clock::now();
        for (const auto& [p, r] : running)
          if (std::chrono::duration<double>(now - r.start).count() > config.wall_limit_s)
            kill(p, SIGKILL);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    if (pid < 0)
      throw std::runtime_error("runInChildren: waitpid failed");
    const auto it = running.find(pid);
    if (it == running.end())
      continue;
    const int i = it->second.job;
    running.erase(it);
    std::optional<std::string> r;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      std::ifstream f(file(i), std::ios::binary);
      std::stringstream ss;
      ss << f.rdbuf();
      r = ss.str();
    }
    std::error_code ec;
    fs::remove(file(i), ec);
    results[static_cast<std::size_t>(i)] = r;
    if (done)
      done(i, r);
  }
  std::error_code ec;
  if (config.scratch_dir.empty())
    fs::remove_all(dir, ec);
  return results;
}

}  // namespace armscye
