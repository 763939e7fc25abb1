// The I/O layer's error type: thrown at load and configuration time, never in a control tick.
#pragma once

#include <stdexcept>

namespace armscye {

/// Exit status of a program that rejected its input (an InputError).
inline constexpr int kExitBadInput = 2;
/// Exit status of a program whose input is valid but describes a set-up that cannot be built
/// (a SetupError: robot placement, reach, mesh, grasp).
inline constexpr int kExitSetupFailure = 3;

/// Bad input file: the message names the file, line/key and what was expected.
/// Command-line tools print it and exit with status kExitBadInput.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Valid input whose set-up cannot be built (an unreachable placement, a mesh that does not
/// load, no node to grasp). Command-line tools print it and exit with status kExitSetupFailure.
struct SetupError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace armscye
