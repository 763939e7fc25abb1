#include "engine/io/posture_csv.hpp"

#include <cmath>

namespace armscye {

const std::vector<std::string>& postureColumns() {
  static const std::vector<std::string> cols = {"shoulder_x", "shoulder_y", "shoulder_z",
                                                "elbow_x",    "elbow_y",    "elbow_z",
                                                "hand_x",     "hand_y",     "hand_z"};
  return cols;
}

ArmPosture postureFromRow(const CsvTable& table, std::size_t row) {
  const auto& cols = postureColumns();
  double v[9];
  for (int i = 0; i < 9; ++i) {
    v[i] = table.rows.at(row)[static_cast<std::size_t>(table.requireColumn(cols[i]))];
  }
  ArmPosture p;
  p.p_s = {v[0], v[1], v[2]};
  p.p_e = {v[3], v[4], v[5]};
  p.p_h = {v[6], v[7], v[8]};
  const std::string at = table.path + ":" + std::to_string(table.lines.at(row)) + ": ";
  // Finite coordinates can still overflow a length (1e200): no posture either.
  if (!std::isfinite(upperArmLength(p))) {
    throw InputError(at + "columns 'elbow_*': upper arm length not finite");
  }
  if (!std::isfinite(forearmLength(p))) {
    throw InputError(at + "columns 'hand_*': forearm length not finite");
  }
  if (upperArmLength(p) < 1e-6) {
    throw InputError(at + "columns 'elbow_*': zero-length upper arm (elbow equals shoulder)");
  }
  if (forearmLength(p) < 1e-6) {
    throw InputError(at + "columns 'hand_*': zero-length forearm (hand equals elbow)");
  }
  return p;
}

PostureSequence readPostureCsv(const std::string& path) {
  std::vector<std::string> required = {"t"};
  required.insert(required.end(), postureColumns().begin(), postureColumns().end());
  CsvTable table = readCsv(path);
  // The project's own time series name their units (t_s, shoulder_x_m, ...): such a column
  // stands for the posture column when that one is absent, so an episode's timeseries.csv is a
  // posture file too.
  for (const std::string& name : required) {
    const int unit = table.columnIndex(name + (name == "t" ? "_s" : "_m"));
    if (table.columnIndex(name) < 0 && unit >= 0)
      table.columns[static_cast<std::size_t>(unit)] = name;
  }
  for (const std::string& name : required)
    table.requireColumn(name);
  if (table.rows.empty()) {
    throw InputError(path + ": no data rows after the header");
  }
  PostureSequence seq;
  const auto ti = static_cast<std::size_t>(table.requireColumn("t"));
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    seq.t.push_back(table.rows[r][ti]);
    seq.postures.push_back(postureFromRow(table, r));
  }
  return seq;
}

void writePostureCsv(const std::string& path, const PostureSequence& seq) {
  std::vector<std::string> cols = {"t"};
  cols.insert(cols.end(), postureColumns().begin(), postureColumns().end());
  std::vector<std::vector<double>> rows;
  rows.reserve(seq.postures.size());
  for (std::size_t i = 0; i < seq.postures.size(); ++i) {
    const ArmPosture& p = seq.postures[i];
    rows.push_back({seq.t[i], p.p_s.x(), p.p_s.y(), p.p_s.z(), p.p_e.x(), p.p_e.y(), p.p_e.z(),
                    p.p_h.x(), p.p_h.y(), p.p_h.z()});
  }
  writeCsvAtomic(path, cols, rows);
}

}  // namespace armscye
