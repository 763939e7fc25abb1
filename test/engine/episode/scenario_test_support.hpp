// What the scenario tests share: a scenario from YAML text, and the error that text gives.
#pragma once

#include <string>

#include "engine/episode/scenario.hpp"

namespace armscye::scenario_test {

/// The scenario of `yaml`, named test.yaml in messages, relative paths against the working folder.
inline Scenario parse(const std::string& yaml) {
  return parseScenario(yaml, "test.yaml", ".");
}

/// The loader's message for `yaml`; "" when it loads.
inline std::string errorOf(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace armscye::scenario_test
