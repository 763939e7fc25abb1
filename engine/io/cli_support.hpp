// One convention for every command-line program of the project (tools/cli/, experiments/):
//   - exit status 0 on success, 1 when the run itself fails (an internal error), 2 on bad input
//     or a bad command line, 3 (armscye-dress) when a valid scenario cannot be built;
//   - every message about a failure is one line "PROGRAM: error: WHAT" on stderr, a bad command
//     line adds "usage: PROGRAM [OPTIONS] (PROGRAM --help lists them)";
//   - a list option takes its values comma- or space-separated (`--q 1,2,3,4` or `--q 1 2 3 4`);
//   - parallelism is `--jobs N`.
// test/tools/cli_convention_test.sh runs every program against these rules.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/csv_table.hpp"

namespace armscye {

/// Prints "NAME: error: MESSAGE" on stderr (the one error format of every program).
inline void printCliError(const std::string& program, const std::string& message) {
  std::fprintf(stderr, "%s: error: %s\n", program.c_str(), message.c_str());
}

/// Prints "NAME: warning: MESSAGE" on stderr.
inline void printCliWarning(const std::string& program, const std::string& message) {
  std::fprintf(stderr, "%s: warning: %s\n", program.c_str(), message.c_str());
}

/// A list option: `count` values (-1: any number), comma- or space-separated.
template <class T>
CLI::Option* addListOption(CLI::App& app, const std::string& name, std::vector<T>& values,
                           const std::string& help, int count = -1) {
  CLI::Option* opt = app.add_option(name, values, help)->delimiter(',');
  if (count > 0) {
    opt->expected(count);
  }
  return opt;
}

/// `--jobs N` (parallel workers) on `app`, with the former name `--workers` kept as an alias
/// that still works but says it is deprecated.
inline CLI::Option* addJobsOption(CLI::App& app, int& jobs, const std::string& help,
                                  const std::string& program) {
  CLI::Option* opt = app.add_option("--jobs", jobs, help);
  app.add_option_function<int>(
         "--workers",
         [&jobs, program](const int& n) {
           jobs = n;
           printCliWarning(program, "--workers is deprecated; use --jobs");
         },
         "deprecated name of --jobs")
      ->excludes(opt);
  return opt;
}

/// Parses the command line: -1 to go on, else the exit status (0 after --help, 2 for a usage
/// error, which counts as bad input).
inline int parseCli(CLI::App& app, int argc, char** argv) {
  if (app.get_name().empty() && argc > 0) {
    app.name(std::filesystem::path(argv[0]).filename().string());
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string name = app.get_name();
    printCliError(name, e.what());
    std::fprintf(stderr, "usage: %s [OPTIONS] (%s --help lists them)\n", name.c_str(),
                 name.c_str());
    return kExitBadInput;
  }
  return -1;
}

/// Parses, then runs `body`, mapping InputError to status 2, SetupError to 3 and other
/// exceptions to 1, each with one "NAME: error:" line.
template <class Body>
int runCli(CLI::App& app, int argc, char** argv, Body&& body) {
  if (const int rc = parseCli(app, argc, argv); rc >= 0) {
    return rc;
  }
  try {
    return std::forward<Body>(body)();
  } catch (const InputError& e) {
    printCliError(app.get_name(), e.what());
    return kExitBadInput;
  } catch (const SetupError& e) {
    printCliError(app.get_name(), e.what());
    return kExitSetupFailure;
  } catch (const std::exception& e) {
    printCliError(app.get_name(), e.what());
    return 1;
  }
}

}  // namespace armscye
