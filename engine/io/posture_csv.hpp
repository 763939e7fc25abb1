// Posture CSV: header t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,hand_x,hand_y,
// hand_z; metres and seconds; any extra columns are ignored. The same names with their units
// (t_s, shoulder_x_m, ...: an episode's timeseries.csv) are read as well.
#pragma once

#include <string>
#include <vector>

#include "controllers/arm_model.hpp"
#include "engine/io/csv_table.hpp"

namespace armscye {

/// Column names of a posture, in the order of ArmPosture {p_s, p_e, p_h}.
const std::vector<std::string>& postureColumns();

struct PostureSequence {
  std::vector<double> t;             ///< [s]
  std::vector<ArmPosture> postures;  ///< [m]
};

/// Reads the posture columns of row `row` of a table; a zero-length segment (shoulder, elbow and
/// hand not distinct) is an InputError naming the file and line.
ArmPosture postureFromRow(const CsvTable& table, std::size_t row);

/// Reads a posture file (at least one row; `t` required). Where a posture column is absent, its
/// unit-suffixed name (`t_s`, `shoulder_x_m`, ... as in an episode's timeseries.csv) is used.
PostureSequence readPostureCsv(const std::string& path);

void writePostureCsv(const std::string& path, const PostureSequence& seq);

}  // namespace armscye
