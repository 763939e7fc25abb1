// The I/O layer's error type: thrown at load and configuration time, never in a control tick.
#pragma once

#include <stdexcept>

namespace armscye {

/// Bad input file: the message names the file, line/key and what was expected.
/// Command-line tools print it and exit with status 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace armscye
