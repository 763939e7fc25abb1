// Scenario files: defaults, overrides, relative paths, and the errors a user sees for bad keys,
// types, values, missing files and unreachable robot bases (file:line:column: key: what).
#include "engine/episode/scenario.hpp"
#include "test/engine/episode/scenario_test_support.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const std::string kKnots =
    "policy:\n  type: knot-path\n  knots: {s: [0, 1], delta_l_m: [0, 0], delta_theta_deg: [0, "
    "0]}\n";

using scenario_test::errorOf;
using scenario_test::parse;

TEST(Scenario, DefaultsAndOverrides) {
  const Scenario s = parse(
      "format_version: 1\nseed: 7\nposture: {elbow_angle_deg: 120}\n"
      "human: {mode: static}\ninteractive: {stretch: false, k_x: 300}\n"
      "garment: {preset: short_rigid_sleeve, nodes: 800}\n"
      "grasp: {mu: 0.2, site: seam}\nestimator: {source: ground_truth, q_weights: identity}\n"
      "cloth: {arm_contact: sparse_sdf}\nmaterial: {bend: 0, bending_rigidity_Nm: 2.3e-5, "
      "tether_strain: 0.09}\n" +
      kKnots);
  EXPECT_EQ(s.scene.seed, 7u);
  EXPECT_EQ(s.scene.material.bend, 0.0);
  EXPECT_EQ(s.scene.material.bending_rigidity, 2.3e-5);
  EXPECT_EQ(s.scene.material.tether_strain, 0.09);
  EXPECT_NEAR(s.scene.elbow_angle, 120.0 * kDeg, 1e-12);
  EXPECT_EQ(s.scene.behaviour.mode, HumanMode::static_arm);
  EXPECT_FALSE(s.controller.stretch_enabled);
  EXPECT_EQ(s.controller.stretch.k_x, 300.0);
  EXPECT_EQ(s.scene.garment, GarmentPreset::short_rigid_sleeve);
  EXPECT_EQ(s.scene.target_nodes, 800);
  EXPECT_EQ(s.scene.grasp.mu, 0.2);
  EXPECT_EQ(s.scene.grasp_site, GraspSite::seam);
  EXPECT_EQ(parse(kKnots).scene.grasp_site, GraspSite::body_edge);
  EXPECT_EQ(s.scene.cloth.arm_contact, ArmContact::sparse_sdf);
  EXPECT_EQ(s.posture_source, PostureSource::ground_truth);
  EXPECT_EQ(s.q_weights, QWeights::identity);
  EXPECT_EQ(s.policy.type, PolicyType::knot_path);
  // untouched keys keep the config structs' defaults
  EXPECT_EQ(s.scene.grasp.grip_force, GraspConfig{}.grip_force);
  EXPECT_EQ(s.limits.duration_s, EpisodeLimits{}.duration_s);
  EXPECT_EQ(parse(kKnots).scene.cloth.arm_contact, ArmContact::exact);
}

TEST(Scenario, RestKeysAndTheirReplacedPredecessors) {
  const Scenario s = parse(
      "limits: {settle_max_s: 3.5}\noutcome: {rest_speed_mps: 0.001, rest_hold_s: 0.8, "
      "ring_speed_window_s: 0.5, success_seam_gap_m: 0.08, elbow_region_m: 0.05}\n" +
      kKnots);
  EXPECT_EQ(s.limits.settle_max_s, 3.5);
  EXPECT_EQ(s.outcome.rest_speed_mps, 0.001);
  EXPECT_EQ(s.outcome.rest_hold_s, 0.8);
  EXPECT_EQ(s.outcome.ring_speed_window_s, 0.5);
  EXPECT_EQ(s.outcome.success_seam_gap_m, 0.08);
  EXPECT_EQ(s.outcome.elbow_region_m, 0.05);
  const Scenario d = parse(kKnots);
  EXPECT_EQ(d.limits.settle_max_s, EpisodeLimits{}.settle_max_s);
  EXPECT_EQ(d.outcome.rest_speed_mps, OutcomeConfig{}.rest_speed_mps);
  // the fixed settle time and the old success rule are gone: the errors name the replacements
  std::string e = errorOf("limits: {settle_s: 1.0}\n" + kKnots);
  EXPECT_NE(e.find("limits.settle_s: replaced by settle_max_s"), std::string::npos) << e;
  e = errorOf("outcome: {success_progress: 0.95}\n" + kKnots);
  EXPECT_NE(e.find("outcome.success_progress: replaced by success_seam_gap_m"), std::string::npos)
      << e;
  e = errorOf("outcome: {rest_speed_mps: 0}\n" + kKnots);
  EXPECT_NE(e.find("outcome.rest_speed_mps: expected a number in"), std::string::npos) << e;
  e = errorOf("limits: {settle_max_s: -1}\n" + kKnots);
  EXPECT_NE(e.find("limits.settle_max_s: expected a number in"), std::string::npos) << e;
}

TEST(Scenario, ShippedScenariosLoad) {
  for (const char* f : {"default.yaml", "demo_search.yaml"}) {
    const std::string path = std::string(ARMSCYE_SOURCE_DIR) + "/assets/scenarios/" + f;
    EXPECT_NO_THROW(loadScenario(path)) << path;
  }
  const Scenario d =
      loadScenario(std::string(ARMSCYE_SOURCE_DIR) + "/assets/scenarios/default.yaml");
  EXPECT_EQ(d.policy.type, PolicyType::dressing_coordinate);
  EXPECT_TRUE(std::filesystem::path(d.policy.file).is_absolute() ||
              std::filesystem::exists(d.policy.file));
}

TEST(Scenario, UnknownKeyNamesLineAndKey) {
  const std::string e =
      errorOf("format_version: 1\nposture:\n  elbow_angle_deg: 100\n  elbw: 3\n" + kKnots);
  EXPECT_NE(e.find("test.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("posture.elbw"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Scenario, WrongTypeAndRange) {
  std::string e = errorOf("posture: {elbow_angle_deg: wide}\n" + kKnots);
  EXPECT_NE(e.find("test.yaml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("posture.elbow_angle_deg: expected a number"), std::string::npos) << e;
  e = errorOf("posture: {elbow_angle_deg: 200}\n" + kKnots);
  EXPECT_NE(e.find("expected a number in [30, 179]"), std::string::npos) << e;
  e = errorOf("human: {mode: grumpy}\n" + kKnots);
  EXPECT_NE(e.find("human.mode: expected one of compliant, non_compliant, static"),
            std::string::npos)
      << e;
  e = errorOf("interactive: {stretch: maybe}\n" + kKnots);
  EXPECT_NE(e.find("interactive.stretch: expected true or false"), std::string::npos) << e;
  e = errorOf("grasp: {mu: .nan}\n" + kKnots);
  EXPECT_NE(e.find("grasp.mu: expected a finite number"), std::string::npos) << e;
  e = errorOf("posture: {shoulder_m: [0, 1]}\n" + kKnots);
  EXPECT_NE(e.find("posture.shoulder_m: expected 3 numbers, got 2"), std::string::npos) << e;
  e = errorOf("garment: {armscye_point_m: [0, 0, .inf]}\n" + kKnots);
  EXPECT_NE(e.find("garment.armscye_point_m[2]: expected a finite number"), std::string::npos) << e;
  e = errorOf("cloth: {sdf_voxel_m: 0.5}\n" + kKnots);
  EXPECT_NE(e.find("cloth.sdf_voxel_m: expected a number in"), std::string::npos) << e;
  e = errorOf("cloth: {arm_contact: voxels}\n" + kKnots);
  EXPECT_NE(e.find("cloth.arm_contact: expected one of exact, sparse_sdf"), std::string::npos) << e;
  e = errorOf("posture: 3\n" + kKnots);
  EXPECT_NE(e.find("posture: expected a map"), std::string::npos) << e;
}

TEST(Scenario, SafetyThresholdsAreKeysWithDocumentedDefaults) {
  const Scenario d = parse(kKnots);
  EXPECT_EQ(d.safety.pull_N, SafetyThresholds{}.pull_N);
  EXPECT_EQ(d.safety.elbow_torque_Nm, SafetyThresholds{}.elbow_torque_Nm);
  const Scenario s = parse(
      "safety: {pull_N: 6, wrist_force_N: 30, shoulder_torque_Nm: 5.5, "
      "elbow_torque_Nm: 2.25}\n" +
      kKnots);
  EXPECT_EQ(s.safety.pull_N, 6.0);
  EXPECT_EQ(s.safety.wrist_force_N, 30.0);
  EXPECT_EQ(s.safety.shoulder_torque_Nm, 5.5);
  EXPECT_EQ(s.safety.elbow_torque_Nm, 2.25);
  std::string e = errorOf("safety: {wrist_force_N: -1}\n" + kKnots);
  EXPECT_NE(e.find("test.yaml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("safety.wrist_force_N: expected a number in"), std::string::npos) << e;
  e = errorOf("safety: {elbow_torque_Nm: 0}\n" + kKnots);
  EXPECT_NE(e.find("safety.elbow_torque_Nm: expected a number in"), std::string::npos) << e;
  e = errorOf("safety: {pull_N: strong}\n" + kKnots);
  EXPECT_NE(e.find("safety.pull_N: expected a number"), std::string::npos) << e;
  e = errorOf("safety: {hand_N: 3}\n" + kKnots);
  EXPECT_NE(e.find("safety.hand_N"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Scenario, MissingFilesAndPolicies) {
  std::string e = errorOf("garment: {file: no_such_mesh.obj}\n" + kKnots);
  EXPECT_NE(e.find("garment.file: file not found"), std::string::npos) << e;
  e = errorOf("policy: {type: knot-path}\n");
  EXPECT_NE(e.find("knot-path needs knots"), std::string::npos) << e;
  e = errorOf(
      "policy:\n  type: knot-path\n  knots: {s: [0, 0], delta_l_m: [0, 0], delta_theta_deg: [0, "
      "0]}\n");
  EXPECT_NE(e.find("s must increase"), std::string::npos) << e;
}

// "Every key is optional": a file with only its format version is the default episode, on the
// shipped policy of the default type (or of the type it names).
TEST(Scenario, OnlyTheFormatVersionIsAValidScenario) {
  const Scenario s = parse("format_version: 1\n");
  EXPECT_EQ(s.policy.type, PolicyType::dressing_coordinate);
  EXPECT_EQ(s.policy.file, defaultPolicyFile(PolicyType::dressing_coordinate));
  EXPECT_TRUE(std::filesystem::exists(s.policy.file)) << s.policy.file;
  EXPECT_NE(makePolicy(s), nullptr);
  const Scenario t = parse("format_version: 1\npolicy: {type: tpgmm}\n");
  EXPECT_EQ(t.policy.file, defaultPolicyFile(PolicyType::tpgmm));
  EXPECT_NE(makePolicy(t), nullptr);
}

TEST(Scenario, UnreachableDressingBase) {
  const std::string e = errorOf("dressing: {base_m: [3, 3, 0]}\n" + kKnots);
  EXPECT_NE(e.find("dressing.base_m: robot base out of reach"), std::string::npos) << e;
}

TEST(Scenario, DuplicateKeyIsAnError) {
  const std::string e = errorOf("seed: 1\nseed: 2\n" + kKnots);
  EXPECT_NE(e.find("test.yaml:2:1: seed: duplicate key"), std::string::npos) << e;
}

TEST(Scenario, SyntaxErrorHasLine) {
  const std::string e = errorOf("posture: {elbow_angle_deg: 100\nseed: 1\n");
  EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
}

TEST(Scenario, RelativePathsResolveAgainstTheFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "armscye_scenario_test";
  std::filesystem::create_directories(dir / "sub");
  std::filesystem::copy_file(
      std::string(ARMSCYE_SOURCE_DIR) + "/assets/garments/long_rigid_sleeve.obj",
      dir / "sub" / "sleeve.obj", std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream f(dir / "s.yaml");
    f << "garment: {file: sub/sleeve.obj}\n" << kKnots;
  }
  const Scenario s = loadScenario((dir / "s.yaml").string());
  EXPECT_EQ(std::filesystem::path(s.scene.garment_file).filename(), "sleeve.obj");
  EXPECT_TRUE(std::filesystem::exists(s.scene.garment_file));
  std::filesystem::remove_all(dir);
}

// Issue: a copied scenario said "file not found: ../policies/..." without where it looked.
TEST(Scenario, AMissingFileNamesItsKeyTheResolvedPathAndTheValue) {
  const std::string e = errorOf("policy: {type: dressing-coordinate, file: ../policies/dc.json}\n");
  const std::string resolved =
      (std::filesystem::current_path().parent_path() / "policies/dc.json").string();
  EXPECT_NE(e.find("policy.file: file not found: " + resolved +
                   " (the value "
                   "'../policies/dc.json' is relative to the file's folder " +
                   std::filesystem::current_path().string() + ")"),
            std::string::npos)
      << e;
}

TEST(Scenario, GarmentFilesTakeAUnitOrScaleAndAnAxis) {
  const std::string mesh =
      std::string(ARMSCYE_SOURCE_DIR) + "/assets/garments/long_rigid_sleeve.obj";
  Scenario s = parse("garment: {file: " + mesh + ", unit: mm, axis: -z}\n" + kKnots);
  EXPECT_DOUBLE_EQ(s.scene.garment_frame.scale, 0.001);
  EXPECT_EQ(s.scene.garment_frame.axis, "-z");
  s = parse("garment: {file: " + mesh + ", scale: 0.0254}\n" + kKnots);
  EXPECT_DOUBLE_EQ(s.scene.garment_frame.scale, 0.0254);
  EXPECT_EQ(s.scene.garment_frame.axis, "x");
  std::string e = errorOf("garment: {file: " + mesh + ", unit: inch}\n" + kKnots);
  EXPECT_NE(e.find("garment.unit: expected one of m, cm, mm, got 'inch'"), std::string::npos) << e;
  e = errorOf("garment: {file: " + mesh + ", axis: up}\n" + kKnots);
  EXPECT_NE(e.find("garment.axis: expected one of x, y, z, -x, -y, -z"), std::string::npos) << e;
  e = errorOf("garment: {file: " + mesh + ", unit: mm, scale: 0.001}\n" + kKnots);
  EXPECT_NE(e.find("garment.scale: give garment.unit or garment.scale, not both"),
            std::string::npos)
      << e;
  e = errorOf("garment: {preset: long_soft_sleeve, unit: mm}\n" + kKnots);
  EXPECT_NE(e.find("garment.unit: only for a garment.file"), std::string::npos) << e;
}

TEST(Scenario, OverridesReplaceThePolicyBeforeValidation) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "armscye_scenario_overrides_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path yaml = dir / "s.yaml";
  {
    std::ofstream f(yaml);
    f << "format_version: 1\npolicy: {type: dressing-coordinate, file: missing.json}\n";
  }
  // the named policy file does not exist: the plain load is bad input
  EXPECT_THROW(loadScenario(yaml.string()), InputError);
  // as a knot path it loads
  const Scenario s = loadScenario(yaml.string(), {"knot-path", std::nullopt});
  EXPECT_EQ(s.policy.type, PolicyType::knot_path);
  // another policy file that exists replaces the missing one
  const std::filesystem::path policy = dir / "p.json";
  {
    std::ofstream f(policy);
    f << "{}\n";
  }
  const Scenario t = loadScenario(yaml.string(), {"tpgmm", policy.string()});
  EXPECT_EQ(t.policy.type, PolicyType::tpgmm);
  EXPECT_EQ(std::filesystem::path(t.policy.file), std::filesystem::absolute(policy));
  EXPECT_THROW(loadScenario((dir / "absent.yaml").string()), InputError);
  std::filesystem::remove_all(dir);
}

// armscye-dress --seed / --set: dotted keys set before validation, so a typo is the loader's
// own "unknown key" error, a value of the wrong type its "expected" error.
TEST(Scenario, SeedAndSetOverridesAreValidatedLikeTheFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "armscye_scenario_set_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path yaml = dir / "s.yaml";
  std::ofstream(yaml) << "format_version: 1\nseed: 3\nposture: {elbow_angle_deg: 100}\n";
  ScenarioOverrides o;
  o.seed = 11;
  o.set = {splitKeyValue("posture.elbow_angle_deg=90", "--set"),
           splitKeyValue("limits.duration_s=2.5", "--set"),
           splitKeyValue("posture.shoulder_m=[0, 0.1, 1]", "--set")};
  const Scenario s = loadScenario(yaml.string(), o);
  EXPECT_EQ(s.scene.seed, 11u);
  EXPECT_NEAR(s.scene.elbow_angle, 90.0 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_EQ(s.limits.duration_s, 2.5);
  const auto errorOf = [&](const std::string& kv) {
    ScenarioOverrides bad;
    bad.set = {splitKeyValue(kv, "--set")};
    try {
      loadScenario(yaml.string(), bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOf("posture.elbow_angel_deg=90").find("posture.elbow_angel_deg: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("limits.duration_s=long").find("limits.duration_s: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf("seed.x=1").find("'seed' is not a map"), std::string::npos);
  EXPECT_THROW(splitKeyValue("no_equals_sign", "--set"), InputError);
  EXPECT_THROW(splitKeyValue("=1", "--set"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace armscye
