#include "engine/episode/scheme_setup.hpp"

#include <utility>

#include "controllers/posture_estimator.hpp"
#include "engine/sim/synthetic_stretch.hpp"

namespace armscye {

Eigen::Vector4d estimatorWeights(const Scenario& scenario, const SceneModel& model) {
  switch (scenario.q_weights) {
    case QWeights::paper:
      return EstimatorConfig{}.Q_diag;
    case QWeights::identity:
      return Eigen::Vector4d::Ones();
    case QWeights::given:
      return scenario.controller.estimator.Q_diag;
    case QWeights::fitted:
      break;
  }
  // The twin's calibration stretch: the synthetic stretch of this arm from its start posture,
  // seeded apart from the episode, its joint angles fitted by (17)-(19).
  SyntheticStretchConfig stretch;
  stretch.seed = scenario.scene.seed + 7919;
  const SyntheticStretch s = synthesizeStretch(model.W_posture0, stretch);
  return fitQ(s.angles);
}

DressingSchemeConfig makeDressingSchemeConfig(const Scenario& scenario, const SceneModel& model) {
  DressingSchemeConfig c;
  c.bimanual = scenario.controller;
  c.bimanual.calibration = model.calibration;
  c.bimanual.estimator.Q_diag = estimatorWeights(scenario, model);
  if (scenario.free_shoulder) {
    c.bimanual.estimator.Q_shoulder.setConstant(scenario.shoulder_weight_per_m2);
    c.bimanual.estimator.tick_s = scenario.scene.dt;  // its prior's time constant, per tick
  }
  c.start_delay_s = scenario.limits.start_delay_s;
  c.force_limit_N = scenario.force_limit_N;
  c.gate = scenario.gate;
  return c;
}

std::unique_ptr<DressingScheme> makeDressingScheme(const Scenario& scenario,
                                                   const DressingScene& scene,
                                                   std::unique_ptr<DressingPolicy> policy) {
  return std::make_unique<DressingScheme>(makeDressingSchemeConfig(scenario, scene.model()),
                                          scene.initialPostureD(), scene.stateI(), scene.stateD(),
                                          std::move(policy));
}

}  // namespace armscye
