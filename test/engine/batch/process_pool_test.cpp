// runInChildren: results in job order whatever the finishing order, a crash, an exception or a
// wall-time kill becomes nullopt (with the runner's label in runJobsInChildren), and the number
// of workers never changes a result.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "engine/batch/job_labels.hpp"
#include "engine/batch/process_pool.hpp"

namespace armscye {
namespace {

TEST(ProcessPool, ResultsComeInJobOrder) {
  const int n = 12;
  ProcessPoolConfig c;
  c.workers = 4;
  std::vector<int> finished;
  const auto r = runInChildren(
      n,
      [](int i) {
        // later jobs finish first
        std::this_thread::sleep_for(std::chrono::milliseconds(5 * (n - i)));
        return std::to_string(i * i);
      },
      c,
      [&](int i, const std::optional<std::string>& x) {
        EXPECT_EQ(x, std::to_string(i * i));
        finished.push_back(i);
      });
  ASSERT_EQ(r.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    EXPECT_EQ(r[static_cast<std::size_t>(i)], std::to_string(i * i)) << i;
  EXPECT_EQ(finished.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(std::set<int>(finished.begin(), finished.end()).size(), static_cast<std::size_t>(n));
}

TEST(ProcessPool, ACrashOrAnExceptionBecomesNullopt) {
  ProcessPoolConfig c;
  c.workers = 3;
  const auto job = [](int i) -> std::string {
    if (i == 2)
      std::abort();
    if (i == 4)
      throw std::runtime_error("job 4 cannot go on");
    return "ok " + std::to_string(i);
  };
  const auto r = runInChildren(6, job, c);
  ASSERT_EQ(r.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    if (i == 2 || i == 4)
      EXPECT_FALSE(r[static_cast<std::size_t>(i)].has_value()) << i;
    else
      EXPECT_EQ(r[static_cast<std::size_t>(i)], "ok " + std::to_string(i));
  }

  const auto detailed = runJobsInChildren(6, job, c);
  EXPECT_EQ(detailed[2].end.signal, SIGABRT);
  EXPECT_EQ(detailed[2].failureLabel(), job_label::kCrashed);
  EXPECT_EQ(detailed[4].end.exit_code, 1);
  EXPECT_EQ(detailed[4].failureLabel(), job_label::kCrashed);
  EXPECT_TRUE(detailed[0].failureLabel().empty());
  EXPECT_TRUE(detailed[0].end.exitedWith(0));
}

TEST(ProcessPool, AHangIsKilledAtTheWallLimit) {
  ProcessPoolConfig c;
  c.workers = 2;
  c.wall_limit_s = 0.3;
  const auto r = runJobsInChildren(
      3,
      [](int i) -> std::string {
        if (i == 1) {
          for (;;)  // job 1 hangs until the pool kills it
            std::this_thread::sleep_for(std::chrono::seconds(1));
        }
        return "done";
      },
      c);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].result, "done");
  EXPECT_EQ(r[2].result, "done");
  EXPECT_FALSE(r[1].result.has_value());
  EXPECT_TRUE(r[1].end.timed_out);
  EXPECT_EQ(r[1].failureLabel(), job_label::kWallTimeout);
  EXPECT_LT(r[1].end.wall_s, 5.0);
}

TEST(ProcessPool, WorkerCountDoesNotChangeResults) {
  // Each job's result depends on its index only (a seeded draw), never on scheduling.
  const auto job = [](int i) {
    std::mt19937 rng(static_cast<unsigned>(i));
    double s = 0.0;
    for (int k = 0; k < 1000; ++k)
      s += std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    return std::to_string(i) + ":" + std::to_string(s);
  };
  ProcessPoolConfig one;
  one.workers = 1;
  const auto base = runInChildren(16, job, one);
  for (int w : {2, 5, 16, 0}) {
    ProcessPoolConfig c;
    c.workers = w;
    EXPECT_EQ(runInChildren(16, job, c), base) << "workers " << w;
  }
}

TEST(ProcessPool, NoJobsAndBadCounts) {
  EXPECT_TRUE(runInChildren(0, [](int) { return std::string(); }).empty());
  EXPECT_THROW(runInChildren(-1, [](int) { return std::string(); }), std::invalid_argument);
}

}  // namespace
}  // namespace armscye
