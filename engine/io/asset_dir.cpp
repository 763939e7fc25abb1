#include "engine/io/asset_dir.hpp"

#include <cstdlib>
#include <system_error>
#include <vector>

#include "engine/io/errors.hpp"

// Set by engine/CMakeLists.txt: the install layout's assets relative to its bin/ folder, and the
// configured install prefix's assets (the last resort).
#ifndef ARMSCYE_ASSETS_FROM_BIN
#define ARMSCYE_ASSETS_FROM_BIN "../share/armscye/assets"
#endif
#ifndef ARMSCYE_INSTALL_ASSET_DIR
#define ARMSCYE_INSTALL_ASSET_DIR "/usr/local/share/armscye/assets"
#endif

namespace armscye {
namespace {

namespace fs = std::filesystem;

fs::path& programSetDir() {
  static fs::path dir;
  return dir;
}

// A folder holds the assets when it has the robot model every scene needs.
bool holdsAssets(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "robots" / "panda.urdf", ec);
}

}  // namespace

void setAssetDir(const fs::path& dir) {
  programSetDir() = dir;
}

fs::path assetDir() {
  std::vector<std::string> tried;
  const auto take = [&](const fs::path& dir, const std::string& why) {
    tried.push_back(dir.string() + " (" + why + ")");
    return holdsAssets(dir);
  };
  if (const char* env = std::getenv("ARMSCYE_ASSET_DIR"); env && *env) {
    // An override is never second-guessed: a wrong one is an error, not a fallback.
    if (take(env, "ARMSCYE_ASSET_DIR"))
      return fs::absolute(env).lexically_normal();
    throw InputError("ARMSCYE_ASSET_DIR=" + std::string(env) +
                     ": not an armscye asset folder (expected robots/panda.urdf in it)");
  }
  if (!programSetDir().empty() && take(programSetDir(), "setAssetDir"))
    return fs::absolute(programSetDir()).lexically_normal();
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = (self.parent_path() / ARMSCYE_ASSETS_FROM_BIN).lexically_normal();
    if (take(beside, "beside the program " + self.string()))
      return beside;
  }
  if (take(ARMSCYE_INSTALL_ASSET_DIR, "the configured install prefix"))
    return fs::path(ARMSCYE_INSTALL_ASSET_DIR);
  std::string list;
  for (const auto& t : tried)
    list += "\n  " + t;
  throw InputError("armscye's assets not found; looked in:" + list +
                   "\nset ARMSCYE_ASSET_DIR to the assets folder (share/armscye/assets of an "
                   "installation, or assets/ of the source tree)");
}

std::string assetPath(const std::string& relative) {
  return (assetDir() / relative).lexically_normal().string();
}

}  // namespace armscye
