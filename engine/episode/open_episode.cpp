#include "engine/episode/open_episode.hpp"

#include <utility>

namespace armscye {
namespace {

// Policy (InputError naming policy.file), then the scheme and the scene. A SetupError from deep
// in the scene names what failed; `name` adds which scenario it was.
std::unique_ptr<Episode> buildEpisode(const Scenario& scenario, const std::string& name,
                                      const GeometryConfig& geometry) {
  std::unique_ptr<DressingPolicy> policy = makePolicy(scenario);
  try {
    return std::make_unique<Episode>(scenario, std::move(policy), geometry);
  } catch (const SetupError& e) {
    throw SetupError(name + ": " + e.what());
  }
}

}  // namespace

std::unique_ptr<Episode> openEpisode(const std::string& path, const ScenarioOverrides& overrides,
                                     const GeometryConfig& geometry) {
  // The file's own path, not the scenario's source: "PATH (with overrides)" names the edited
  // text whose lines the loader's messages count, but a set-up failure is the file's.
  return buildEpisode(loadScenario(path, overrides), path, geometry);
}

std::unique_ptr<Episode> openEpisode(const Scenario& scenario, const GeometryConfig& geometry) {
  return buildEpisode(scenario, scenario.source, geometry);
}

}  // namespace armscye
