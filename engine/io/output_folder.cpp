#include "engine/io/output_folder.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace armscye {

bool matchesOutputPattern(const std::string& name, const std::string& pattern) {
  // Iterative glob with one backtrack point: the last '*' seen.
  std::size_t n = 0, p = 0, star = std::string::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = n;
    } else if (p < pattern.size() && pattern[p] == name[n]) {
      ++p;
      ++n;
    } else if (star != std::string::npos) {
      p = star + 1;
      n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*')
    ++p;
  return p == pattern.size();
}

int clearOwnOutputs(const std::string& dir, const std::vector<std::string>& patterns) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return 0;
  std::vector<fs::path> doomed;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    // ".NAME.tmp" is the atomic writers' temporary of NAME.
    const bool tmp = name.size() > 5 && name.front() == '.' && name.ends_with(".tmp");
    if (tmp)
      name = name.substr(1, name.size() - 5);
    for (const std::string& pattern : patterns) {
      const bool folder = !pattern.empty() && pattern.back() == '/';
      const std::string bare = folder ? pattern.substr(0, pattern.size() - 1) : pattern;
      if (folder != (e.is_directory(ec) && !tmp))
        continue;
      if (matchesOutputPattern(name, bare)) {
        doomed.push_back(e.path());
        break;
      }
    }
  }
  for (const fs::path& p : doomed) {
    fs::remove_all(p, ec);
    if (ec)
      throw std::runtime_error(p.string() +
                               ": cannot remove the earlier run's output: " + ec.message());
  }
  return static_cast<int>(doomed.size());
}

}  // namespace armscye
