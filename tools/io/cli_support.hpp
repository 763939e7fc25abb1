// Shared exit-code policy of the command-line programs: bad input -> message and status 2,
// any other failure -> message and status 1.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <utility>

#include "tools/io/csv_table.hpp"

namespace armscye {

template <class Body>
int runCli(CLI::App& app, int argc, char** argv, Body&& body) {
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
  try {
    return std::forward<Body>(body)();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: failed: %s\n", app.get_name().c_str(), e.what());
    return 1;
  }
}

}  // namespace armscye
