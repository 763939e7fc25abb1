#include "engine/io/csv_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace armscye {
namespace {

std::string writeTemp(const std::string& name, const std::string& content) {
  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "csv";
  std::filesystem::create_directories(dir);
  std::string path = (dir / name).string();
  std::ofstream(path) << content;
  return path;
}

std::string errorOf(const std::string& path, const std::vector<std::string>& req = {}) {
  try {
    readCsv(path, req);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvTable, ReadsNumbersAndLines) {
  const auto p = writeTemp("ok.csv", "a, b ,c\n1,2.5,-3e-2\n\n4,5,6\r\n");
  const CsvTable t = readCsv(p, {"a", "c"});
  ASSERT_EQ(t.columns.size(), 3u);
  EXPECT_EQ(t.columns[1], "b");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(t.rows[0][2], -0.03);
  EXPECT_EQ(t.lines[1], 4);
  EXPECT_EQ(t.columnIndex("c"), 2);
  EXPECT_EQ(t.columnIndex("zz"), -1);
}

TEST(CsvTable, ErrorsNameFileLineAndColumn) {
  const auto p1 = writeTemp("nan.csv", "x,y\n1,2\n3,nan\n");
  EXPECT_EQ(errorOf(p1), p1 + ":3: column 'y': expected a finite number, got 'nan'");
  const auto p2 = writeTemp("word.csv", "x,y\n1,abc\n");
  EXPECT_EQ(errorOf(p2), p2 + ":2: column 'y': expected a finite number, got 'abc'");
  const auto p3 = writeTemp("short.csv", "x,y\n1\n");
  EXPECT_EQ(errorOf(p3), p3 + ":2: expected 2 cells as in the header, got 1");
  const auto p4 = writeTemp("missing.csv", "x,y\n1,2\n");
  EXPECT_EQ(errorOf(p4, {"z"}), p4 + ":1: missing column 'z' (header is 'x,y')");
  const auto p5 = writeTemp("empty.csv", "");
  EXPECT_EQ(errorOf(p5), p5 + ": empty file, expected a header row");
  const auto p6 = writeTemp("inf.csv", "x\ninf\n");
  EXPECT_NE(errorOf(p6).find("expected a finite number"), std::string::npos);
  const auto p7 = writeTemp("dup.csv", "x,x\n1,2\n");
  EXPECT_NE(errorOf(p7).find("twice"), std::string::npos);
  const auto p8 = writeTemp("trail.csv", "x\n1.5x\n");
  EXPECT_NE(errorOf(p8).find("got '1.5x'"), std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/file.csv").find("cannot open"), std::string::npos);
}

TEST(CsvTable, AtomicWriteRoundTripsDoubles) {
  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "csv" / "sub";
  const std::string path = (dir / "rt.csv").string();
  const double v = 0.1 + 0.2;
  writeCsvAtomic(path, {"a", "b"}, {{v, -1e-300}, {1.0 / 3.0, 12345.678}});
  EXPECT_FALSE(std::filesystem::exists(dir / ".rt.csv.tmp"));
  const CsvTable t = readCsv(path);
  EXPECT_EQ(t.rows[0][0], v);
  EXPECT_EQ(t.rows[0][1], -1e-300);
  EXPECT_EQ(t.rows[1][0], 1.0 / 3.0);
}

TEST(CsvTable, TextCellsNamesNumbersAndEmpty) {
  const auto dir = std::filesystem::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "csv";
  const std::string path = (dir / "text.csv").string();
  writeTextCsvAtomic(path, {"method", "psi_deg", "distance_m"},
                     {{"tpgmm", csvNumber(0.1 + 0.2), ""}, {"a,b", csvNumber(90.0), "say \"x\""}});
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(
      text,
      "method,psi_deg,distance_m\ntpgmm,0.30000000000000004,\n\"a,b\",90,\"say \"\"x\"\"\"\n");
  EXPECT_EQ(csvNumber(std::nan("")), "");  // no number: an empty cell, never "nan"
  EXPECT_EQ(csvNumber(-1e-300), "-1e-300");
}

}  // namespace
}  // namespace armscye
