// The asset folder is found at run time: the environment override first, then the program's
// choice, then beside the running program (here the build tree's share/armscye/assets link).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/io/asset_dir.hpp"
#include "engine/io/errors.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

TEST(AssetDir, FoundBesideTheProgramOverriddenByTheEnvironment) {
  ::unsetenv("ARMSCYE_ASSET_DIR");
  setAssetDir({});
  // The test binary lives in build/test: build/share/armscye/assets is the source's assets.
  const fs::path found = assetDir();
  EXPECT_TRUE(fs::equivalent(found, fs::path(ARMSCYE_SOURCE_DIR) / "assets")) << found;
  EXPECT_TRUE(fs::is_regular_file(assetPath("policies/dressing_coordinate.json")));

  // A copy elsewhere, chosen by the program, then by the environment (which wins).
  const fs::path copy = fs::temp_directory_path() / "armscye_asset_dir_test";
  fs::remove_all(copy);
  fs::create_directories(copy / "robots");
  fs::copy_file(fs::path(ARMSCYE_SOURCE_DIR) / "assets/robots/panda.urdf",
                copy / "robots/panda.urdf");
  setAssetDir(copy);
  EXPECT_EQ(assetDir(), copy);
  setAssetDir({});
  ::setenv("ARMSCYE_ASSET_DIR", copy.c_str(), 1);
  setAssetDir(fs::path(ARMSCYE_SOURCE_DIR) / "assets");
  EXPECT_EQ(assetDir(), copy);
  EXPECT_EQ(assetPath("robots/panda.urdf"), (copy / "robots/panda.urdf").string());

  // A wrong override is an error naming it, never a silent fallback.
  ::setenv("ARMSCYE_ASSET_DIR", "/nonexistent/assets", 1);
  try {
    (void)assetDir();
    ADD_FAILURE() << "a wrong ARMSCYE_ASSET_DIR was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ARMSCYE_ASSET_DIR=/nonexistent/assets: not an armscye "
                                         "asset folder"),
              std::string::npos)
        << e.what();
  }
  ::unsetenv("ARMSCYE_ASSET_DIR");
  setAssetDir({});
  fs::remove_all(copy);
}

}  // namespace
}  // namespace armscye
