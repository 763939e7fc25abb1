// Shared harness of the bad-input catalogues: write each malformed file, run its loader, and
// check that it throws `Error` with the expected message fragment.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace armscye {

struct BadInput {
  std::string name;      ///< file name (and test label; the extension picks assimp's importer)
  std::string text;      ///< file content
  std::string expected;  ///< message fragment; "{F}" stands for the file's path
};

inline std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

/// Writes each case, runs `load` on it and checks it throws `Error` with the fragment.
template <class Error>
void expectAllRejected(const std::string& loader, const std::vector<BadInput>& cases,
                       const std::function<void(const std::string&)>& load) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "bad_inputs" / loader;
  fs::create_directories(dir);
  for (const BadInput& c : cases) {
    SCOPED_TRACE(loader + "/" + c.name);
    const std::string path = (dir / c.name).string();
    std::ofstream(path, std::ios::binary) << c.text;
    const std::string expected = replaceAll(c.expected, "{F}", path);
    try {
      load(path);
      ADD_FAILURE() << "accepted; expected: " << expected;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << "message: " << e.what() << "\nexpected fragment: " << expected;
    }
  }
}

}  // namespace armscye
