// Demonstration CSV: one file per kinesthetic demonstration, header row, columns
//   t,x,y,z,qx,qy,qz,qw   the dressing gripper: time [s], position [m], orientation (quaternion)
//   shoulder_x..hand_z    the static arm posture [m] (read from the first row)
// in any order; extra columns are ignored. t must increase strictly, quaternions must be
// non-zero (they are normalised). Errors name the file, the line and the column (InputError).
#pragma once

#include <string>
#include <vector>

#include "controllers/dressing_policy.hpp"

namespace armscye {

/// Gripper columns of a demonstration file, in order.
const std::vector<std::string>& demonstrationColumns();

/// Reads one demonstration (at least 2 rows); its name is the file name without directory.
Demonstration readDemonstrationCsv(const std::string& path);

/// Reads every *.csv file of a directory, sorted by name (at least one).
std::vector<Demonstration> readDemonstrationDir(const std::string& dir);

void writeDemonstrationCsv(const std::string& path, const Demonstration& demo);

}  // namespace armscye
