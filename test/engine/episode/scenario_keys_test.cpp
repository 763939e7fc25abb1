// The scenario keys' one description, walked by the reader and by the reference: both must know
// the same keys, the reader must put a key's value where the reference reads it, the ranges the
// reference states must be the ones the reader enforces, and the defaults must be the config
// structs'.
#include "engine/episode/scenario_keys.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "engine/episode/scenario.hpp"
#include "test/engine/episode/scenario_test_support.hpp"

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const std::string kMesh =
    std::string(ARMSCYE_SOURCE_DIR) + "/assets/garments/long_rigid_sleeve.obj";
const std::string kPolicy =
    std::string(ARMSCYE_SOURCE_DIR) + "/assets/policies/dressing_coordinate.json";

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
    parts.push_back(key.substr(start, dot - start));
  parts.push_back(key.substr(start));
  return parts;
}

// node[parts[i]][parts[i + 1]]... = value, creating the maps on the way.
void setKey(YAML::Node node, const std::vector<std::string>& parts, std::size_t i,
            const YAML::Node& value) {
  if (i + 1 == parts.size()) {
    node[parts[i]] = value;
    return;
  }
  if (!node[parts[i]].IsMap())
    node[parts[i]] = YAML::Node(YAML::NodeType::Map);
  setKey(node[parts[i]], parts, i + 1, value);
}

// A file setting `key` to `value` (YAML text), with what that key needs beside it.
std::string fileWith(const std::string& key, const std::string& value) {
  YAML::Node root = YAML::Load("{format_version: 1}");
  const auto set = [&](const std::string& k, const std::string& v) {
    setKey(root, split(k), 0, YAML::Load(v));
  };
  if (key == "garment.unit" || key == "garment.scale" || key == "garment.axis")
    set("garment.file", kMesh);
  if (key == "human.push_force_N" || key == "human.push_target_m")
    set("human.mode", "non_compliant");
  if (key == "material.mu_kinetic")  // kinetic at most static
    set("material.mu_static", "5");
  if (key == "material.mu_static")
    set("material.mu_kinetic", "0");
  if (key.rfind("policy.knots.", 0) == 0 || (key == "policy.type" && value == "knot-path"))
    set("policy",
        "{type: knot-path, knots: {s: [0, 1], delta_l_m: [0, 0], delta_theta_deg: [0, 0]}}");
  set(key, value);
  YAML::Emitter out;
  out << root;
  return out.c_str();
}

using scenario_test::errorOf;
using scenario_test::parse;

std::string text(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Keys a file sets (not the sections' own rows nor retired keys).
std::vector<ScenarioKeyInfo> settableKeys() {
  std::vector<ScenarioKeyInfo> keys;
  for (const ScenarioKeyInfo& k : scenarioKeys())
    if (k.type != "section" && k.type != "retired")
      keys.push_back(k);
  return keys;
}

// A valid value for a key that is not its default (YAML text).
std::string valueFor(const ScenarioKeyInfo& k) {
  if (k.has_range) {
    const double x = k.lo + 0.375 * (k.hi - k.lo);  // inside, away from the defaults
    return text(k.type == "integer" ? std::round(x) : x);
  }
  if (k.type == "choice" || k.type == "choice or 4 numbers")
    return k.choices.back();
  if (k.type == "true/false")
    return k.default_text == "true" ? "false" : "true";
  if (k.type == "[x, y, z]")
    return k.key == "dressing.base_m" ? "[0.3, -0.4, 0.7]" : "[0.25, -0.125, 1.5]";
  if (k.type == "4 numbers")
    return "[1, 2, 3, 0.5]";
  if (k.type == "list")
    return "[0, 0.25]";
  if (k.type == "file")
    return k.key == "garment.file" ? kMesh : kPolicy;
  ADD_FAILURE() << k.key << ": no test value for type " << k.type;
  return "";
}

const ScenarioKeyInfo& row(const std::vector<ScenarioKeyInfo>& rows, const std::string& key) {
  const auto it = std::find_if(rows.begin(), rows.end(),
                               [&](const ScenarioKeyInfo& k) { return k.key == key; });
  if (it == rows.end())
    throw std::runtime_error("no key " + key);
  return *it;
}

// The reference's text of a value ("`seam`", "[1, 2]", "0.25") equals YAML text `want`.
void expectSameValue(const std::string& key, const std::string& shown, const std::string& want) {
  std::string plain = shown;
  plain.erase(std::remove(plain.begin(), plain.end(), '`'), plain.end());
  const YAML::Node a = YAML::Load(plain), b = YAML::Load(want);
  ASSERT_EQ(a.IsSequence(), b.IsSequence()) << key << ": shows " << shown << ", set " << want;
  const auto same = [&](const YAML::Node& x, const YAML::Node& y) {
    double u = 0.0, v = 0.0;
    if (YAML::convert<double>::decode(x, u) && YAML::convert<double>::decode(y, v))
      EXPECT_NEAR(u, v, 1e-12 * std::max(1.0, std::fabs(v))) << key;  // degrees go via radians
    else
      EXPECT_EQ(x.Scalar(), y.Scalar()) << key;
  };
  if (!a.IsSequence())
    return same(a, b);
  ASSERT_EQ(a.size(), b.size()) << key;
  for (std::size_t i = 0; i < a.size(); ++i)
    same(a[i], b[i]);
}

// The reader puts every key's value where the reference reads it: a file setting one key to a
// value other than its default loads to a scenario whose description shows that value.
TEST(ScenarioKeys, EachKeyReadIsTheFieldTheReferenceShows) {
  for (const ScenarioKeyInfo& k : settableKeys()) {
    const std::string value = valueFor(k);
    SCOPED_TRACE(k.key + " = " + value);
    Scenario s;
    ASSERT_NO_THROW(s = parse(fileWith(k.key, value))) << fileWith(k.key, value);
    if (k.key == "format_version")
      continue;  // one value only
    expectSameValue(k.key, row(scenarioKeys(s), k.key).default_text, value);
  }
  // The other form of the weights: 4 numbers.
  const Scenario s = parse("estimator: {q_weights: [1, 2, 3, 0.5]}\n");
  EXPECT_EQ(s.q_weights, QWeights::given);
  EXPECT_EQ(row(scenarioKeys(s), "estimator.q_weights").default_text, "[1, 2, 3, 0.5]");
}

// Every choice the reference lists is accepted.
TEST(ScenarioKeys, EveryChoiceIsAccepted) {
  for (const ScenarioKeyInfo& k : settableKeys()) {
    for (const std::string& c : k.choices) {
      SCOPED_TRACE(k.key + " = " + c);
      Scenario s;
      ASSERT_NO_THROW(s = parse(fileWith(k.key, c)));
      EXPECT_EQ(row(scenarioKeys(s), k.key).default_text, "`" + c + "`");
    }
  }
}

// The ranges in the reference are the reader's: both ends accepted, beyond them an error that
// names the file, line, column and key.
TEST(ScenarioKeys, TheReferenceRangesAreTheReaders) {
  for (const ScenarioKeyInfo& k : settableKeys()) {
    if (!k.has_range)
      continue;
    const bool integer = k.type == "integer";
    // 1 % of the range's size beyond it (a whole number for an integer, at least 1)
    const double size = std::max(1e-3, std::max(std::fabs(k.lo), std::fabs(k.hi)));
    const double step = integer ? std::max(1.0, std::round(0.01 * size)) : 0.01 * size;
    for (const double x : {k.lo, k.hi}) {
      SCOPED_TRACE(k.key + " = " + text(x));
      EXPECT_NO_THROW(parse(fileWith(k.key, text(x))));
    }
    const std::regex located("^test\\.yaml:[0-9]+:[0-9]+: " +
                             std::regex_replace(k.key, std::regex("\\."), "\\.") + ": ");
    for (const double x : {k.lo - step, k.hi + step}) {
      const std::string e = errorOf(fileWith(k.key, text(x)));
      EXPECT_TRUE(std::regex_search(e, located)) << k.key << " = " << text(x) << ": " << e;
    }
  }
}

// The unknown-key error lists what the reader read: per section, the reference's keys.
TEST(ScenarioKeys, TheReaderAndTheReferenceKnowTheSameKeys) {
  std::set<std::string> sections = {""};
  for (const ScenarioKeyInfo& k : scenarioKeys())
    if (k.type == "section")
      sections.insert(k.key);
  for (const std::string& section : sections) {
    SCOPED_TRACE("section '" + section + "'");
    const std::string prefix = section.empty() ? "" : section + ".";
    std::set<std::string> listed;
    for (const ScenarioKeyInfo& k : scenarioKeys()) {
      if (k.key.rfind(prefix, 0) == 0 && k.key.find('.', prefix.size()) == std::string::npos)
        listed.insert(k.key.substr(prefix.size()));
    }
    const std::string e = errorOf(fileWith(prefix + "no_such_key", "1"));
    const std::string head = prefix + "no_such_key: unknown key (expected one of: ";
    const std::size_t at = e.find(head);
    ASSERT_NE(at, std::string::npos) << e;
    std::set<std::string> read;
    std::string names = e.substr(at + head.size());
    names = names.substr(0, names.find(')'));
    for (std::size_t start = 0; start < names.size();) {
      const std::size_t comma = std::min(names.find(", ", start), names.size());
      read.insert(names.substr(start, comma - start));
      start = comma + 2;
    }
    EXPECT_EQ(read, listed) << e;
  }
}

// The defaults shown are the config structs' initializers, never numbers typed again.
TEST(ScenarioKeys, DefaultsAreTheConfigStructs) {
  const std::vector<ScenarioKeyInfo> rows = scenarioKeys();
  const auto number = [&](const std::string& key) {
    return std::stod(row(rows, key).default_text);
  };
  const DressingSceneConfig scene;
  EXPECT_EQ(number("arm.upper_arm_m"), scene.arm_body.l_upper);
  EXPECT_EQ(number("arm.hand_offset_m"), ArmRadii{}.hand_offset);
  EXPECT_NEAR(number("posture.elbow_angle_deg"), scene.elbow_angle / kDeg, 1e-12);
  EXPECT_EQ(number("garment.nodes"), scene.target_nodes);
  EXPECT_EQ(number("cloth.dt_s"), ClothWorldConfig{}.dt);
  EXPECT_EQ(number("material.mu_static"), materialPreset(scene.garment).mu_static);
  EXPECT_EQ(number("grasp.grip_force_N"), GraspConfig{}.grip_force);
  EXPECT_EQ(number("dressing.translational_stiffness"), CartesianImpedanceConfig{}.stiffness(0, 0));
  EXPECT_EQ(number("limits.settle_max_s"), EpisodeLimits{}.settle_max_s);
  EXPECT_EQ(number("outcome.rest_speed_mps"), OutcomeConfig{}.rest_speed_mps);
  EXPECT_EQ(number("safety.pull_N"), SafetyThresholds{}.pull_N);
  EXPECT_EQ(number("safety.shoulder_torque_Nm"), SafetyThresholds{}.shoulder_torque_Nm);
  EXPECT_EQ(row(rows, "human.stiffness_Nm_per_rad").default_text, "[8, 8, 4, 4]");
  EXPECT_EQ(HumanBehaviourConfig{}.stiffness, Eigen::Vector4d(8, 8, 4, 4));
  EXPECT_EQ(row(rows, "grasp.site").default_text, "`body_edge`");
  EXPECT_EQ(row(rows, "policy.progress_rate").default_text, "none");
  // And an empty file loads to exactly these defaults.
  const std::vector<ScenarioKeyInfo> loaded = scenarioKeys(parse("format_version: 1\n"));
  ASSERT_EQ(loaded.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].key != "policy.file") {  // the shipped policy, filled in by the reader
      EXPECT_EQ(loaded[i].default_text, rows[i].default_text) << rows[i].key;
    }
  }
}

// A range error, as ever: file, line and column of the value, the dotted key, what was expected.
TEST(ScenarioKeys, ARangeErrorNamesTheFileLineColumnAndKey) {
  EXPECT_EQ(errorOf("format_version: 1\narm:\n  forearm_m: 0.9\n"),
            "test.yaml:3:14: arm.forearm_m: expected a number in [0.1, 0.6], got 0.9");
  EXPECT_EQ(errorOf("limits: {settle_s: 2}\n"),
            "test.yaml:1:20: limits.settle_s: replaced by settle_max_s: the episode now waits for "
            "the cloth to rest (outcome: rest_speed_mps, rest_hold_s) at most settle_max_s after "
            "the policy converged");
}

// Presets reset their section before its other keys; a given key still overrides the preset.
TEST(ScenarioKeys, PresetsComeFirstInTheirSection) {
  Scenario s = parse("arm: {upper_arm_m: 0.3, preset: human1}\n");
  EXPECT_EQ(s.scene.arm_body.l_upper, 0.3);
  EXPECT_EQ(s.scene.arm_body.l_fore, armPreset(ArmPreset::human1).l_fore);
  s = parse("garment: {preset: long_soft_sleeve}\nmaterial: {bend: 0.5}\n");
  EXPECT_EQ(s.scene.material.bend, 0.5);
  EXPECT_EQ(s.scene.material.stretch, materialPreset(GarmentPreset::long_soft_sleeve).stretch);
  EXPECT_EQ(row(scenarioKeys(s), "garment.preset").default_text, "`long_soft_sleeve`");
  EXPECT_EQ(std::stod(row(scenarioKeys(s), "material.stretch").default_text),
            materialPreset(GarmentPreset::long_soft_sleeve).stretch);
}

// The Markdown: between its markers, a heading per section, a row per key.
TEST(ScenarioKeys, MarkdownHasARowPerKey) {
  const std::string md = scenarioKeyMarkdown();
  EXPECT_EQ(md.rfind(std::string(kScenarioKeysBegin) + "\n", 0), 0u);
  EXPECT_EQ(md.substr(md.size() - std::string(kScenarioKeysEnd).size() - 1),
            std::string(kScenarioKeysEnd) + "\n");
  for (const ScenarioKeyInfo& k : scenarioKeys()) {
    const std::string line =
        k.type == "section" ? "\n### `" + k.key + "`\n" : "\n| `" + k.key + "` |";
    EXPECT_NE(md.find(line), std::string::npos) << k.key;
    EXPECT_EQ(k.doc.find('|'), std::string::npos) << k.key << ": a '|' breaks the table";
  }
}

// results.json's scenario.keys is the key table's walk of the loaded scenario: its values in
// their types, and, written back as a file, the same settings again (a run can be repeated from
// its results.json alone).
TEST(ScenarioKeys, TheKeyTreeLoadsToTheSameSettings) {
  const std::string path = std::string(ARMSCYE_SOURCE_DIR) + "/assets/scenarios/default.yaml";
  const Scenario shipped = loadScenario(path);
  const nlohmann::json keys = scenarioKeysJson(shipped);
  EXPECT_EQ(keys["format_version"], 1);
  EXPECT_EQ(keys["posture"]["elbow_angle_deg"], 100);
  EXPECT_EQ(keys["interactive"]["stretch"], true);
  EXPECT_EQ(keys["garment"]["preset"], "long_rigid_sleeve");
  EXPECT_EQ(keys["policy"]["type"], "dressing-coordinate");
  EXPECT_TRUE(keys["arm"]["upper_arm_radius_m"].is_number());
  EXPECT_FALSE(keys["garment"].contains("file"));  // unset: left out, not null
  const Scenario again = parseScenario(keys.dump(), "keys.json", ".");
  EXPECT_EQ(scenarioKeysJson(again), keys);
  EXPECT_EQ(again.scene.elbow_angle, shipped.scene.elbow_angle);
  EXPECT_EQ(again.policy.file, shipped.policy.file);
  // a changed setting shows in its place
  ScenarioOverrides o;
  o.set = {{"grasp.mu", "0.25"}, {"posture.upper_arm_yaw_deg", "-20"}};
  const nlohmann::json changed = scenarioKeysJson(loadScenario(path, o));
  EXPECT_EQ(changed["grasp"]["mu"], 0.25);
  EXPECT_EQ(changed["posture"]["upper_arm_yaw_deg"], -20);
  EXPECT_NE(changed, keys);
}

// Values an experiment computes (a perturbed friction, a heading in radians plus a drawn offset)
// are not short decimals: the key tree must still load to the same doubles, bit for bit.
TEST(ScenarioKeys, TheKeyTreeKeepsComputedValuesExactly) {
  const std::string path = std::string(ARMSCYE_SOURCE_DIR) + "/assets/scenarios/default.yaml";
  Scenario sc = loadScenario(path);
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  sc.scene.material.mu_kinetic *= 1.0 + 0.1 * (0.1 + 0.2);  // 17 digits to be exact
  sc.scene.upper_arm_yaw += 3.7 * kDeg;
  sc.scene.elbow_angle = 0.1 + 0.2 + sc.scene.elbow_angle;
  const Scenario again = parseScenario(scenarioKeysJson(sc).dump(), "keys.json", ".");
  EXPECT_EQ(again.scene.material.mu_kinetic, sc.scene.material.mu_kinetic);
  EXPECT_EQ(again.scene.upper_arm_yaw, sc.scene.upper_arm_yaw);
  EXPECT_EQ(again.scene.elbow_angle, sc.scene.elbow_angle);
  // and the shipped defaults keep their tidy text
  EXPECT_EQ(scenarioKeysJson(loadScenario(path))["posture"]["upper_arm_yaw_deg"], -30);
}

// A person who moves: the keys land in the behaviour and the estimator; bad values are named.
TEST(ScenarioKeys, APersonWhoMovesReadsItsKeysAndNamesBadOnes) {
  const Scenario still = parse("format_version: 1\n");
  EXPECT_FALSE(shoulderMoves(still.scene.behaviour.shoulder_motion));
  EXPECT_FALSE(elbowTorqueActs(still.scene.behaviour.elbow_torque));
  EXPECT_FALSE(still.free_shoulder);  // the paper's estimator
  EXPECT_FALSE(still.controller.estimator.Q_shoulder.allFinite());
  const Scenario moving = parse(
      "format_version: 1\n"
      "human:\n"
      "  shoulder_motion: {ramp_x_m: 0.05, ramp_start_s: 1, ramp_duration_s: 3, sway_y_m: 0.02}\n"
      "  elbow_torque: {torque_Nm: 4, start_s: 2, hold_s: 5}\n"
      "estimator: {free_shoulder: true, shoulder_weight_per_m2: 3e4, shoulder_return_s: 8}\n");
  const HumanBehaviourConfig& b = moving.scene.behaviour;
  EXPECT_EQ(b.shoulder_motion.W_ramp, Eigen::Vector3d(0.05, 0, 0));
  EXPECT_EQ(b.shoulder_motion.W_sway_amplitude, Eigen::Vector3d(0, 0.02, 0));
  EXPECT_EQ(b.shoulder_motion.ramp_start_s, 1.0);
  EXPECT_EQ(b.shoulder_motion.ramp_duration_s, 3.0);
  EXPECT_EQ(b.elbow_torque.torque_Nm, 4.0);
  EXPECT_EQ(b.elbow_torque.hold_s, 5.0);
  EXPECT_TRUE(moving.free_shoulder);
  EXPECT_EQ(moving.shoulder_weight_per_m2, 3e4);
  EXPECT_EQ(moving.controller.estimator.shoulder_return_s, 8.0);
  EXPECT_EQ(errorOf("human: {shoulder_motion: {ramp_x_m: 0.5}}\n"),
            "test.yaml:1:37: human.shoulder_motion.ramp_x_m: expected a number in [-0.3, 0.3], "
            "got 0.5");
  EXPECT_NE(errorOf("human: {shoulder_motion: {ramp_duration_s: 0}}\n")
                .find("human.shoulder_motion.ramp_duration_s: expected a number in [0.01, 600]"),
            std::string::npos);
  EXPECT_NE(errorOf("human: {elbow_torque: {torque_Nm: 80}}\n")
                .find("human.elbow_torque.torque_Nm: expected a number in [-50, 50], got 80"),
            std::string::npos);
  EXPECT_NE(errorOf("estimator: {shoulder_weight_per_m2: 0}\n")
                .find("estimator.shoulder_weight_per_m2: expected a number in [1, "),
            std::string::npos);
  EXPECT_NE(errorOf("human: {shoulder_motion: {ramp_n: 1}}\n")
                .find("human.shoulder_motion.ramp_n: unknown key"),
            std::string::npos);
}

}  // namespace
}  // namespace armscye
