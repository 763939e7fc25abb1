#include "engine/io/demonstration_csv.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/io/csv_table.hpp"
#include "engine/io/posture_csv.hpp"

namespace armscye {

const std::vector<std::string>& demonstrationColumns() {
  static const std::vector<std::string> c = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
  return c;
}

Demonstration readDemonstrationCsv(const std::string& path) {
  std::vector<std::string> required = demonstrationColumns();
  required.insert(required.end(), postureColumns().begin(), postureColumns().end());
  const CsvTable table = readCsv(path, required);
  if (table.rows.size() < 2)
    throw InputError(path + ": a demonstration needs at least 2 rows");
  Demonstration d;
  d.name = std::filesystem::path(path).filename().string();
  d.posture = postureFromRow(table, 0);
  std::vector<int> col;
  for (const std::string& c : demonstrationColumns())
    col.push_back(table.requireColumn(c));
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    auto v = [&](int i) { return row[static_cast<std::size_t>(col[static_cast<std::size_t>(i)])]; };
    const std::string at = path + ":" + std::to_string(table.lines[r]) + ": ";
    if (!d.t.empty() && !(v(0) > d.t.back())) {
      throw InputError(at + "column 't': expected a time greater than the previous row's");
    }
    Eigen::Quaterniond q(v(7), v(4), v(5), v(6));
    if (q.norm() < 1e-9)
      throw InputError(at + "columns 'qx,qy,qz,qw': zero quaternion");
    // An overflowing norm (components ~1e200) would normalise to a zero quaternion.
    if (!std::isfinite(q.norm()))
      throw InputError(at + "columns 'qx,qy,qz,qw': quaternion norm not finite");
    d.t.push_back(v(0));
    d.x.emplace_back(v(1), v(2), v(3));
    d.q.push_back(q.normalized());
  }
  return d;
}

std::vector<Demonstration> readDemonstrationDir(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(dir + ": not a directory");
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".csv")
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InputError(dir + ": no .csv demonstration files");
  std::vector<Demonstration> demos;
  demos.reserve(files.size());
  for (const std::string& f : files)
    demos.push_back(readDemonstrationCsv(f));
  return demos;
}

void writeDemonstrationCsv(const std::string& path, const Demonstration& demo) {
  std::vector<std::string> cols = demonstrationColumns();
  cols.insert(cols.end(), postureColumns().begin(), postureColumns().end());
  const ArmPosture& p = demo.posture;
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < demo.t.size(); ++i) {
    const Eigen::Quaterniond& q = demo.q[i];
    rows.push_back({demo.t[i], demo.x[i].x(), demo.x[i].y(), demo.x[i].z(), q.x(), q.y(), q.z(),
                    q.w(), p.p_s.x(), p.p_s.y(), p.p_s.z(), p.p_e.x(), p.p_e.y(), p.p_e.z(),
                    p.p_h.x(), p.p_h.y(), p.p_h.z()});
  }
  writeCsvAtomic(path, cols, rows);
}

}  // namespace armscye
