#include "engine/batch/process_pool.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <thread>

namespace armscye {

std::string_view ChildJob::failureLabel() const {
  if (result)
    return {};
  const std::string_view l = armscye::failureLabel(end);
  return l.empty() ? std::string_view(job_label::kInvalidResult) : l;
}

std::vector<ChildJob> runJobsInChildren(int n, const std::function<std::string(int)>& job,
                                        const ProcessPoolConfig& config,
                                        const std::function<void(int, const ChildJob&)>& done) {
  namespace fs = std::filesystem;
  if (n < 0)
    throw std::invalid_argument("runInChildren: job count " + std::to_string(n) + " is negative");
  const int workers = config.workers > 0
                          ? config.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // One scratch folder per call: two pools of one process never share result files.
  static std::atomic<int> calls{0};
  const fs::path dir =
      config.scratch_dir.empty()
          ? fs::temp_directory_path() /
                ("armscye-pool-" + std::to_string(::getpid()) + "-" + std::to_string(calls++))
          : fs::path(config.scratch_dir);
  fs::create_directories(dir);
  const auto file = [&](int i) { return dir / ("job-" + std::to_string(i) + ".out"); };

  std::vector<ChildJob> results(static_cast<std::size_t>(n));
  std::vector<Child> running;
  std::map<pid_t, int> job_of;
  ChildOptions options;
  options.wall_limit_s = config.wall_limit_s;
  int next = 0;
  try {
    while (next < n || !running.empty()) {
      while (next < n && static_cast<int>(running.size()) < workers) {
        const int i = next;
        const Child c = startCallback([&] { return job(i); }, file(i), options);
        running.push_back(c);
        job_of[c.pid] = i;
        ++next;
      }
      const std::optional<ChildEnd> end = waitAny(running, 1.0);
      if (!end)
        continue;
      const auto it = job_of.find(end->pid);
      const int i = it->second;
      job_of.erase(it);
      ChildJob& r = results[static_cast<std::size_t>(i)];
      r.end = *end;
      r.result = takeResult(*end, file(i));
      if (done)
        done(i, r);
    }
  } catch (...) {
    killAll(running);  // no child outlives a failed pool
    throw;
  }
  std::error_code ec;
  if (config.scratch_dir.empty())
    fs::remove_all(dir, ec);
  return results;
}

std::vector<std::optional<std::string>> runInChildren(
    int n, const std::function<std::string(int)>& job, const ProcessPoolConfig& config,
    const std::function<void(int, const std::optional<std::string>&)>& done) {
  std::function<void(int, const ChildJob&)> each;
  if (done)
    each = [&](int i, const ChildJob& r) { done(i, r.result); };
  std::vector<ChildJob> jobs = runJobsInChildren(n, job, config, each);
  std::vector<std::optional<std::string>> results;
  results.reserve(jobs.size());
  for (auto& j : jobs)
    results.push_back(std::move(j.result));
  return results;
}

}  // namespace armscye
