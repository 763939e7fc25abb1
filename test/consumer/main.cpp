// Uses an installed armscye: an arm-model call (controllers), the shipped dressing-coordinate
// policy read from the installation's assets (I/O layer), and a short episode of the shipped
// default scenario (engine). Exit 0 when all three behave.
#include <cstdio>
#include <exception>
#include <memory>
#include <variant>

#include "controllers/arm_model.hpp"
#include "controllers/dressing_policy.hpp"
#include "engine/episode/episode.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/io/asset_dir.hpp"
#include "engine/io/model_json.hpp"

int main() {
  try {
    armscye::ArmPosture p;
    p.p_e = {0.25, 0.0, 0.0};
    p.p_h = {0.25, 0.26, 0.0};
    const double psi = armscye::elbowAngle(p);
    std::printf("armscye consumer: elbow angle %.1f deg\n", psi * 180.0 / 3.14159265358979);
    if (!(psi > 1.5 && psi < 1.65))
      return 1;

    // The installation's assets, unless ARMSCYE_ASSET_DIR says otherwise.
    armscye::setAssetDir(ARMSCYE_INSTALLED_ASSETS);
    std::printf("armscye consumer: assets %s\n", armscye::assetDir().c_str());
    const armscye::PolicyModel model =
        armscye::readPolicyJson(armscye::assetPath("policies/dressing_coordinate.json"));
    const auto* dc = std::get_if<armscye::DressingCoordinateModel>(&model);
    if (!dc)
      return 1;
    std::printf("armscye consumer: policy with %d + %d components\n", dc->delta_l.numComponents(),
                dc->delta_theta.numComponents());

    // 0.4 s of the default scenario: the scene builds, the robots start, the policy moves.
    armscye::Scenario scenario =
        armscye::loadScenario(armscye::assetPath("scenarios/default.yaml"));
    scenario.limits.duration_s = 0.4;
    armscye::Episode episode(scenario, std::make_unique<armscye::DressingCoordinatePolicy>(*dc));
    const armscye::EpisodeResult& r = episode.run();
    std::printf("armscye consumer: episode %s after %.2f s simulated\n",
                armscye::outcomeName(r.outcome).c_str(), r.metrics.sim_time_s);
    return r.outcome == armscye::Outcome::timeout && r.metrics.sim_time_s > 0.39 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armscye consumer: %s\n", e.what());
    return 1;
  }
}
