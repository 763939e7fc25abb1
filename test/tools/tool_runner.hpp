// Runs one of the project's command-line programs and captures its status and output.
#pragma once

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace armscye::test {

struct ToolRun {
  int status = -1;
  std::string output;
};

/// `args` starts with the program name; it runs from the build's tools/ folder.
inline ToolRun runTool(const std::string& args) {
  const std::string cmd = std::string(ARMSCYE_BINARY_DIR) + "/tools/" + args + " 2>&1";
  ToolRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) {
    return r;
  }
  std::array<char, 512> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) {
    r.output += buf.data();
  }
  const int st = pclose(pipe);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::filesystem::path toolTmpDir(const std::string& name) {
  auto d = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / name;
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace armscye::test
