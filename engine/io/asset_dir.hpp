// Where the shipped assets are (robots/, scenarios/, policies/, garments/, demos/, sweeps/):
// found at run time, never a build-tree path compiled in, so an installed program works from any
// folder and a lab's own program can use an installation's assets. In this order:
//   1. the environment variable ARMSCYE_ASSET_DIR (an override);
//   2. a folder the program set with setAssetDir() (e.g. find_package(armscye)'s
//      ARMSCYE_ASSET_DIR, passed in by the consumer's build);
//   3. share/armscye/assets beside the running program's folder: PREFIX/bin/../share/... for an
//      installed program; the build tree links build/share/armscye/assets to the source's assets,
//      so its programs (build/tools, build/experiments) and tests (build/test) find them the same
//      way;
//   4. the installation prefix chosen at configure time (CMAKE_INSTALL_PREFIX/share/...).
#pragma once

#include <filesystem>
#include <string>

namespace armscye {

/// The asset folder (absolute). Throws InputError naming every place it looked when none holds
/// the assets.
std::filesystem::path assetDir();

/// `relative` (e.g. "policies/dressing_coordinate.json") inside assetDir().
std::string assetPath(const std::string& relative);

/// Makes `dir` the asset folder unless ARMSCYE_ASSET_DIR is set; empty: forget it.
void setAssetDir(const std::filesystem::path& dir);

}  // namespace armscye
