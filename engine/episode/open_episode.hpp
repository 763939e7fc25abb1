// The one way from a scenario to a ready episode, for armscye-dress and Python's armscye.Episode:
// the scenario with its overrides, its policy, the scheme and the scene. The expected failures
// come typed from where they are thrown, so a caller maps them without guessing: a file or key
// that does not validate is an InputError (armscye-dress exits 2), a valid scenario whose scene
// cannot be built (an unreachable placement, a mesh that does not load, no node to grasp) a
// SetupError (exit 3). Anything else is an internal error.
#pragma once

#include <memory>
#include <string>

#include "engine/episode/episode.hpp"
#include "engine/episode/geometry_recorder.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/io/errors.hpp"

namespace armscye {

/// Loads the scenario file at `path` with `overrides` (--seed, --set KEY=VALUE), builds its
/// policy, scheme and scene and returns the episode before its first tick; its scenario is
/// episode->scenario(). Throws InputError ("file:line:column: key: problem", a file that is not
/// there) or SetupError ("PATH: what cannot be built").
std::unique_ptr<Episode> openEpisode(const std::string& path,
                                     const ScenarioOverrides& overrides = {},
                                     const GeometryConfig& geometry = {});

/// The same from a scenario already loaded (Python's Episode(scenario)); a SetupError starts
/// with scenario.source.
std::unique_ptr<Episode> openEpisode(const Scenario& scenario, const GeometryConfig& geometry = {});

}  // namespace armscye
