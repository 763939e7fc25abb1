// The outcome labels a batch runner gives a job that did not end with a label of its own: one
// vocabulary for experiments (runEpisodes), calibration and sweeps (runSweep), so a table of
// outcomes means the same thing whichever runner filled it. A job that ended normally carries its
// episode's label instead (success, stuck_at_elbow, ...); these names never clash with those.
//
//   label            meaning
//   crashed          the child crashed or was killed: a signal, or an exit status other than 0,
//                    kExitBadInput and kExitSetupFailure (an internal error exits 1)
//   wall_timeout     the wall-time limit killed it (SIGKILL to its whole process group)
//   bad_scenario     the program rejected its input: exit kExitBadInput (2); its log says why
//   setup_failure    the scenario is valid but cannot be built (placement, reach, mesh): exit
//                    kExitSetupFailure (3), or an experiment's child that failed building it
//   invalid_result   the child ended normally (exit 0) without a readable result or label
#pragma once

#include <array>
#include <string_view>

#include "engine/io/errors.hpp"

namespace armscye::job_label {

/// The child crashed or was killed (a signal not sent by the wall-time limit, or an exit status
/// other than 0, kExitBadInput and kExitSetupFailure).
inline constexpr const char* kCrashed = "crashed";
/// The wall-time limit killed the child (SIGKILL to its process group).
inline constexpr const char* kWallTimeout = "wall_timeout";
/// The program rejected its input (exit status kExitBadInput): a bad scenario file or option.
inline constexpr const char* kBadScenario = "bad_scenario";
/// The scenario is valid but cannot be built: robot placement, reach, mesh loading, grasp.
inline constexpr const char* kSetupFailure = "setup_failure";
/// The child exited 0 without a readable result (no results.json, no label, unparsable).
inline constexpr const char* kInvalidResult = "invalid_result";

/// Every label above, for checks and documentation tables.
inline constexpr std::array<const char*, 5> kAll = {kCrashed, kWallTimeout, kBadScenario,
                                                    kSetupFailure, kInvalidResult};

/// True when `label` is one of the runner's labels (not an episode's own).
constexpr bool isRunnerLabel(std::string_view label) {
  for (const char* l : kAll) {
    if (label == l)
      return true;
  }
  return false;
}

/// The exit statuses the labels above are read from (engine/io/errors.hpp; runCli maps
/// InputError and SetupError to them).
using armscye::kExitBadInput;
using armscye::kExitSetupFailure;

}  // namespace armscye::job_label
