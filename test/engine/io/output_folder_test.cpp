// A used output folder: only the program's own names (and their temporaries) are removed.
#include "engine/io/output_folder.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace armscye {
namespace {

namespace fs = std::filesystem;

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

TEST(OutputFolder, PatternsMatchLikeAShellGlob) {
  EXPECT_TRUE(matchesOutputPattern("fig11_case3.png", "fig11_case*.png"));
  EXPECT_TRUE(matchesOutputPattern("start.png", "start.png"));
  EXPECT_TRUE(matchesOutputPattern("geometry_t.npy", "geometry_*"));
  EXPECT_TRUE(matchesOutputPattern("a", "*"));
  EXPECT_FALSE(matchesOutputPattern("fig11_case3.csv", "fig11_case*.png"));
  EXPECT_FALSE(matchesOutputPattern("my_start.png", "start.png"));
  EXPECT_FALSE(matchesOutputPattern("start.png.bak", "start.png"));
}

TEST(OutputFolder, RemovesOnlyTheProgramsOwnOutputs) {
  const fs::path d = fs::temp_directory_path() / "armscye_output_folder_test";
  fs::remove_all(d);
  touch(d / "start.png");
  touch(d / "elbow.png");
  touch(d / ".end.png.tmp");
  touch(d / "notes.txt");
  touch(d / "my_figure.png");
  touch(d / "episodes" / "a" / "results.json");
  touch(d / "keep" / "start.png");
  EXPECT_EQ(clearOwnOutputs(d.string(), {"start.png", "elbow.png", "end.png", "episodes/"}), 4);
  EXPECT_FALSE(fs::exists(d / "start.png"));
  EXPECT_FALSE(fs::exists(d / "elbow.png"));
  EXPECT_FALSE(fs::exists(d / ".end.png.tmp"));
  EXPECT_FALSE(fs::exists(d / "episodes"));
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  EXPECT_TRUE(fs::exists(d / "my_figure.png"));
  EXPECT_TRUE(fs::exists(d / "keep" / "start.png"));  // not the program's: a sub-folder of its own
  EXPECT_EQ(clearOwnOutputs((d / "missing").string(), {"*"}), 0);
  fs::remove_all(d);
}

}  // namespace
}  // namespace armscye
