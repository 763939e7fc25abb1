// Shared harness of the kill-mid-write tests: a forked child rewrites one file over and over and
// is SIGKILLed after seeded random delays; after each kill the folder is inspected.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <thread>

namespace armscye {

/// What the kills left behind, summed over all kills.
struct KillStats {
  int kills = 0;
  int target_absent = 0;    ///< no target yet (the child was killed before its first rename)
  int target_complete = 0;  ///< target held one of the complete contents
  int target_torn = 0;      ///< target held anything else (a truncated or mixed file)
  int temp_left = 0;        ///< a temporary file was left behind
  int temp_partial = 0;     ///< ... and it was shorter than any complete content: a kill mid-write
};

struct KillTest {
  std::filesystem::path dir;    ///< emptied first; the child writes only `dir / target`
  std::string target;           ///< file name of the result
  std::string temp;             ///< file name of the writer's temporary file
  std::uintmax_t min_size = 0;  ///< size of the shortest complete content
  int kills = 30;               ///< children forked and killed (at least)
  /// Kills go on past `kills`, up to `max_kills`, until this holds (e.g. "a kill landed
  /// mid-write"): where a kill lands depends on the machine's speed and load, so a fixed count
  /// can miss the window the test is about.
  std::function<bool(const KillStats&)> enough;
  int max_kills = 400;
  int max_delay_us = 20000;        ///< kill delay drawn from [0, max_delay_us]
  unsigned seed = 1;               ///< delays are reproducible
  std::function<void(int)> write;  ///< in the child: writes complete content `i % 2`
  std::function<bool(const std::filesystem::path&)> complete;  ///< target is a complete content
};

/// Runs the kills; reports anything but the target and the temporary in the folder, and a
/// target that vanishes after it existed, as failures.
inline KillStats killWriterRepeatedly(const KillTest& t) {
  namespace fs = std::filesystem;
  fs::remove_all(t.dir);
  fs::create_directories(t.dir);
  std::mt19937 rng(t.seed);
  std::uniform_int_distribution<int> delay_us(0, t.max_delay_us);
  KillStats s;
  bool had_target = false;
  for (int k = 0; k < t.kills || (t.enough && !t.enough(s) && k < t.max_kills); ++k) {
    const int delay = delay_us(rng);
    const pid_t pid = ::fork();
    if (pid < 0) {
      ADD_FAILURE() << "fork failed";
      return s;
    }
    if (pid == 0) {
      // Child: dies with the test; gives up after 5 s so a lost kill cannot hang the suite.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      for (int i = 0; std::chrono::steady_clock::now() < end; ++i)
        t.write(i);
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    SCOPED_TRACE("kill " + std::to_string(k) + " after " + std::to_string(delay) + " us");
    // Killed while writing: a child that finished or failed on its own proves nothing.
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
    ++s.kills;
    for (const auto& e : fs::directory_iterator(t.dir)) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == t.target || name == t.temp) << "unexpected file " << name;
    }
    const fs::path target = t.dir / t.target;
    if (!fs::exists(target)) {
      EXPECT_FALSE(had_target) << t.target << " vanished after it had been written";
      ++s.target_absent;
    } else if (t.complete(target)) {
      had_target = true;
      ++s.target_complete;
    } else {
      had_target = true;
      ++s.target_torn;
    }
    const fs::path temp = t.dir / t.temp;
    if (fs::exists(temp)) {
      ++s.temp_left;
      s.temp_partial += fs::file_size(temp) < t.min_size ? 1 : 0;
    }
  }
  return s;
}

}  // namespace armscye
