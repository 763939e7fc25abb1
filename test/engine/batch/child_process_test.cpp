// The child-process core of every batch runner: how a child ended (exit status, signal, wall-time
// kill), its whole process group killed at the limit and at its end, killed with its parent, a
// callback's result carried back, and the runner's label of each end.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "engine/batch/child_process.hpp"
#include "engine/batch/job_labels.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  fs::path d = fs::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "child_process" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The process ID a shell child wrote into `file` (waits for it to appear).
pid_t pidFrom(const fs::path& file) {
  for (int i = 0; i < 500; ++i) {
    std::ifstream in(file);
    pid_t pid = 0;
    if (in >> pid)
      return pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return 0;
}

/// True once `pid` is gone or a zombie (killed, not yet reaped by its new parent), within 5 s.
bool endsSoon(pid_t pid) {
  for (int i = 0; i < 500; ++i) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text;
    std::getline(stat, text);
    const auto close = text.rfind(')');
    if (!stat || close == std::string::npos || text.substr(close + 2, 1) == "Z")
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(ChildProcess, NormalExitReportsStatusAndTime) {
  const ChildEnd e = waitChild(startChild([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return 0;
  }));
  EXPECT_GT(e.pid, 0);
  EXPECT_EQ(e.exit_code, 0);
  EXPECT_EQ(e.signal, 0);
  EXPECT_FALSE(e.timed_out);
  EXPECT_TRUE(e.exitedWith(0));
  EXPECT_GE(e.wall_s, 0.05);
  EXPECT_LT(e.wall_s, 5.0);
  EXPECT_TRUE(failureLabel(e).empty());  // a clean exit: its result decides

  const ChildEnd t = waitChild(startCommand({"/bin/true"}));
  EXPECT_TRUE(t.exitedWith(0));
}

TEST(ChildProcess, ExitStatusesGiveTheRunnersLabels) {
  const auto exit_with = [](int code) {
    return waitChild(startCommand({"/bin/sh", "-c", "exit " + std::to_string(code)}));
  };
  const ChildEnd two = exit_with(job_label::kExitBadInput);
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_EQ(two.signal, 0);
  EXPECT_EQ(failureLabel(two), job_label::kBadScenario);
  EXPECT_EQ(failureLabel(exit_with(job_label::kExitSetupFailure)), job_label::kSetupFailure);
  EXPECT_EQ(failureLabel(exit_with(1)), job_label::kCrashed);
  EXPECT_EQ(failureLabel(waitChild(startChild([] { return 2; }))), job_label::kBadScenario);
  EXPECT_TRUE(job_label::isRunnerLabel(failureLabel(two)));
  EXPECT_FALSE(job_label::isRunnerLabel("success"));
}

TEST(ChildProcess, CrashBySignalIsCrashed) {
  const ChildEnd e = waitChild(startChild([]() -> int { std::abort(); }));
  EXPECT_EQ(e.signal, SIGABRT);
  EXPECT_EQ(e.exit_code, -1);
  EXPECT_FALSE(e.timed_out);
  EXPECT_FALSE(e.exitedWith(0));
  EXPECT_EQ(failureLabel(e), job_label::kCrashed);

  const ChildEnd thrown = waitChild(startChild([]() -> int { throw std::runtime_error("boom"); }));
  EXPECT_EQ(thrown.exit_code, 1);
  EXPECT_EQ(failureLabel(thrown), job_label::kCrashed);
}

TEST(ChildProcess, HangIsKilledAtTheWallLimitWithItsWholeGroup) {
  const fs::path d = scratch("hang");
  ChildOptions o;
  o.wall_limit_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const ChildEnd e = waitChild(startCommand(
      {"/bin/sh", "-c", "sleep 100 & echo $! > " + (d / "grandchild").string() + "; sleep 100"},
      o));
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(e.timed_out);
  EXPECT_EQ(e.signal, SIGKILL);
  EXPECT_GE(e.wall_s, 0.3);
  EXPECT_LT(waited, 5.0);
  EXPECT_EQ(failureLabel(e), job_label::kWallTimeout);
  const pid_t grandchild = pidFrom(d / "grandchild");
  ASSERT_GT(grandchild, 0);
  EXPECT_TRUE(endsSoon(grandchild)) << "the hanging child's own child survived";
}

TEST(ChildProcess, StragglersDieWhenTheChildEnds) {
  const fs::path d = scratch("stragglers");
  const ChildEnd e = waitChild(startCommand(
      {"/bin/sh", "-c", "sleep 100 & echo $! > " + (d / "grandchild").string() + "; exit 0"}));
  EXPECT_TRUE(e.exitedWith(0));
  const pid_t grandchild = pidFrom(d / "grandchild");
  ASSERT_GT(grandchild, 0);
  EXPECT_TRUE(endsSoon(grandchild));
}

TEST(ChildProcess, ChildDiesWithItsParent) {
  const fs::path d = scratch("orphan");
  // A go-between process starts a hanging child, then is killed -9: the child must not survive.
  const pid_t middle = ::fork();
  ASSERT_GE(middle, 0);
  if (middle == 0) {
    const Child c = startCommand({"/bin/sleep", "100"});
    std::ofstream(d / "child") << c.pid << "\n";
    ::pause();
    ::_exit(0);
  }
  const pid_t child = pidFrom(d / "child");
  ::kill(middle, SIGKILL);
  ::waitpid(middle, nullptr, 0);
  ASSERT_GT(child, 0);
  EXPECT_TRUE(endsSoon(child));
}

TEST(ChildProcess, CallbackResultRoundTrip) {
  const fs::path d = scratch("callback");
  std::string big(1 << 20, 'x');  // larger than a pipe buffer
  big[7] = '\0';
  big.back() = '\n';
  const fs::path file = d / "result";
  const ChildEnd e = waitChild(startCallback([&] { return big; }, file));
  ASSERT_TRUE(e.exitedWith(0));
  const std::optional<std::string> r = takeResult(e, file);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(*r, big);
  EXPECT_FALSE(fs::exists(file));

  const ChildEnd failed =
      waitChild(startCallback([]() -> std::string { throw std::runtime_error("no"); }, file));
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_FALSE(takeResult(failed, file).has_value());
}

TEST(ChildProcess, LogFileAndExecFailure) {
  const fs::path d = scratch("log");
  ChildOptions o;
  o.log_file = d / "child.log";
  o.null_stdin = true;
  const ChildEnd e = waitChild(startCommand({"/bin/sh", "-c", "echo out; echo err >&2; cat"}, o));
  EXPECT_TRUE(e.exitedWith(0));  // cat read /dev/null, not the test's stdin
  EXPECT_EQ(readText(o.log_file), "out\nerr\n");

  const ChildEnd missing = waitChild(startCommand({(d / "no-such-program").string()}, o));
  EXPECT_EQ(missing.exit_code, 127);
  EXPECT_EQ(failureLabel(missing), job_label::kCrashed);
  EXPECT_NE(readText(o.log_file).find("exec of " + (d / "no-such-program").string() + " failed"),
            std::string::npos)
      << readText(o.log_file);
  EXPECT_THROW(startCommand({}), std::invalid_argument);
}

TEST(ChildProcess, WaitAnyReturnsTheFirstToEndAndKillAllStopsTheRest) {
  std::vector<Child> running = {startCommand({"/bin/sleep", "100"}), startChild([] {
                                  std::this_thread::sleep_for(std::chrono::milliseconds(50));
                                  return 5;
                                })};
  const pid_t sleeper = running[0].pid;
  EXPECT_FALSE(waitAny(running, 0.0).has_value());  // none has ended yet
  const std::optional<ChildEnd> first = waitAny(running, 10.0);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->exit_code, 5);
  ASSERT_EQ(running.size(), 1u);
  EXPECT_FALSE(waitAny(running, 0.05).has_value());
  const std::vector<ChildEnd> rest = killAll(running);
  EXPECT_TRUE(running.empty());
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].pid, sleeper);
  EXPECT_EQ(rest[0].signal, SIGKILL);
  EXPECT_FALSE(rest[0].timed_out);
  EXPECT_FALSE(waitAny(running, 0.0).has_value());  // nothing to wait for
}

}  // namespace
}  // namespace armscye
