// The dressing scheme of a scenario, built in one place: the scenario's controller settings,
// the scene's calibration (noisy if configured), the estimator's Q and the start delay.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "controllers/dressing_scheme.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace armscye {

/// Q of the estimator: the paper's (19), identity, the scenario's four values, or fitted
/// (17)-(18) to a synthetic stretch of this scenario's arm by its own optimal stretch direction.
Eigen::Vector4d estimatorWeights(const Scenario& scenario, const SceneModel& model);

/// The scheme's configuration for `scenario` on a scene built from it.
DressingSchemeConfig makeDressingSchemeConfig(const Scenario& scenario, const SceneModel& model);

/// The scheme on the scene's initial states (D's known start posture, both robots' states).
/// Throws on a degenerate posture or no policy.
std::unique_ptr<DressingScheme> makeDressingScheme(const Scenario& scenario,
                                                   const DressingScene& scene,
                                                   std::unique_ptr<DressingPolicy> policy);

}  // namespace armscye
