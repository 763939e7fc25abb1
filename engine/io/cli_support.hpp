// Shared exit-code policy of the command-line programs: bad input -> message and status 2,
// any other failure -> message and status 1.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <utility>

#include "engine/io/csv_table.hpp"

namespace armscye {

/// Parses the command line: -1 to go on, else the exit status (0 after --help, 2 for a usage
/// error, which counts as bad input).
inline int parseCli(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return -1;
}

/// Parses, then runs `body`, mapping InputError to status 2 and other exceptions to 1.
template <class Body>
int runCli(CLI::App& app, int argc, char** argv, Body&& body) {
  if (const int rc = parseCli(app, argc, argv); rc >= 0) {
    return rc;
  }
  try {
    return std::forward<Body>(body)();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return kExitBadInput;
  } catch (const SetupError& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return kExitSetupFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: failed: %s\n", app.get_name().c_str(), e.what());
    return 1;
  }
}

}  // namespace armscye
