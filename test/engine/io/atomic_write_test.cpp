// A killed writer never leaves a truncated result: writeFileAtomic (engine/io/csv_table.hpp),
// which results.json, timeseries.csv, the sweep summaries and the model files go through, is
// SIGKILLed mid-write over and over; the target is always absent or one complete content.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "engine/io/csv_table.hpp"
#include "test/kill_writer_support.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

// Two complete contents of different lengths (4 MiB and 3 MiB, each with a trailer line), so a
// truncated or mixed file equals neither.
const std::string& content(int i) {
  static const std::string a = std::string(4 << 20, 'a') + "\nend of content A\n";
  static const std::string b = std::string(3 << 20, 'b') + "\nend of content B\n";
  return i % 2 == 0 ? a : b;
}

bool holdsACompleteContent(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return s == content(0) || s == content(1);
}

KillTest killTest(const std::string& name, std::function<void(int)> write) {
  KillTest t;
  t.dir = fs::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "atomic_write" / name;
  t.target = "results.json";
  t.temp = ".results.json.tmp";  // writeFileAtomic's temporary (see csv_table.cpp)
  t.min_size = content(1).size();
  t.seed = 8;
  t.write = std::move(write);
  t.complete = holdsACompleteContent;
  return t;
}

TEST(AtomicWrite, KilledWriterLeavesTargetAbsentOrComplete) {
  const fs::path target =
      fs::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "atomic_write" / "atomic" / "results.json";
  KillTest t = killTest("atomic", [&](int i) { writeFileAtomic(target.string(), content(i)); });
  t.enough = [](const KillStats& k) { return k.temp_partial > 0 && k.target_complete > 0; };
  const KillStats s = killWriterRepeatedly(t);
  EXPECT_EQ(s.target_torn, 0);
  EXPECT_EQ(s.target_absent + s.target_complete, s.kills);
  // Not vacuous: some kills landed mid-write (a partial temporary, which the target never
  // became) and some after a rename. The leftover temporary is hidden, ends in ".tmp" and is
  // replaced by the next write of the same file, so no reader takes it for a result.
  EXPECT_GT(s.temp_partial, 0);
  EXPECT_GT(s.target_complete, 0);
  std::printf("%d kills: %d target absent, %d complete, %d temporaries left (%d partial)\n",
              s.kills, s.target_absent, s.target_complete, s.temp_left, s.temp_partial);
}

TEST(AtomicWrite, HarnessCatchesANonAtomicWriter) {
  // The same kills on a plain overwrite in place tear the target: the harness can fail.
  const fs::path target =
      fs::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "atomic_write" / "in_place" / "results.json";
  KillTest t = killTest("in_place", [&](int i) {
    std::ofstream out(target, std::ios::binary | std::ios::trunc);
    out << content(i);
  });
  t.enough = [](const KillStats& k) { return k.target_torn > 0; };
  const KillStats s = killWriterRepeatedly(t);
  EXPECT_GT(s.target_torn, 0);
}

}  // namespace
}  // namespace armscye
