#include "engine/episode/scenario.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <variant>

#include <yaml-cpp/yaml.h>

#include "engine/episode/scenario_keys.hpp"
#include "engine/io/asset_dir.hpp"
#include "engine/io/model_json.hpp"
#include "engine/io/yaml_reader.hpp"

namespace armscye {

std::string defaultPolicyFile(PolicyType type) {
  const char* name = type == PolicyType::tpgmm ? "tpgmm.json" : "dressing_coordinate.json";
  return assetPath(std::string("policies/") + name);
}

std::string policyTypeName(PolicyType type) {
  switch (type) {
    case PolicyType::dressing_coordinate:
      return "dressing-coordinate";
    case PolicyType::tpgmm:
      return "tpgmm";
    case PolicyType::knot_path:
      return "knot-path";
  }
  return "?";
}

std::string postureSourceName(PostureSource source) {
  return source == PostureSource::estimated ? "estimated" : "ground_truth";
}

Scenario parseScenario(const std::string& yaml, const std::string& source,
                       const std::string& base_dir) {
  const YAML::Node root = parseYaml(yaml, source);
  if (!root || root.IsNull())
    throw ScenarioError(source + ": empty scenario file");
  YamlSection top(root, source, "");
  Scenario sc;
  sc.source = source;
  readScenarioKeys(top, base_dir, sc);  // every key: engine/episode/scenario_keys.cpp
  const DressingSceneConfig& c = sc.scene;

  // Reach: D must bring the armscye to the shoulder (I's reach to the hand is checked by the
  // scene's IK). A Panda reaches about 0.855 m from its shoulder (joint 2, 0.333 m above the base).
  const auto reach = [&](const char* key, const Eigen::Isometry3d& W_T_B,
                         const Eigen::Vector3d& W_p) {
    const Eigen::Vector3d shoulder = W_T_B * Eigen::Vector3d(0, 0, 0.333);
    const double d = (W_p - shoulder).norm();
    if (d > 0.855) {
      std::ostringstream os;
      os << source << ": " << key << ": robot base out of reach: the target is " << d
         << " m from the robot's shoulder joint (a Panda reaches 0.855 m)";
      throw ScenarioError(os.str());
    }
  };
  reach("dressing.base_m", c.W_T_B_D, c.W_p_shoulder);
  return sc;
}

namespace {

// Sets a dotted key of a scenario map to a YAML value (a number, a word, a [list] or a {map}).
void setScenarioKey(YAML::Node& root, const std::string& key, const std::string& value_text) {
  const std::string where = "--set " + key;
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": the value is not YAML: " + e.what());
  }
  const bool is_file = key.size() >= 4 && key.compare(key.size() - 4, 4, "file") == 0;
  if (is_file && value.IsScalar() && std::filesystem::path(value.Scalar()).is_relative())
    value = std::filesystem::absolute(value.Scalar()).lexically_normal().string();
  YAML::Node node = root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot - start);
    if (part.empty())
      throw InputError(where + ": expected a dotted key like posture.elbow_angle_deg");
    if (dot == std::string::npos) {
      node[part] = value;
      return;
    }
    YAML::Node child = node[part];
    if (!child || child.IsNull()) {
      node[part] = YAML::Node(YAML::NodeType::Map);
      child = node[part];
    }
    if (!child.IsMap())
      throw InputError(where + ": '" + key.substr(0, dot) + "' is not a map in the scenario");
    node.reset(child);
    start = dot + 1;
  }
}

}  // namespace

std::pair<std::string, std::string> splitKeyValue(const std::string& text,
                                                  const std::string& option) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(option + " '" + text + "': expected key=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

Scenario loadScenario(const std::string& path, const ScenarioOverrides& overrides) {
  std::ifstream in(path);
  if (!in)
    throw InputError(path + ": cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const std::string base_dir = dir.empty() ? "." : dir.string();
  try {
    if (!overrides.policy_type && !overrides.policy_file && !overrides.seed &&
        overrides.set.empty())
      return parseScenario(ss.str(), path, base_dir);
    // Edit the policy map and the keys, then validate the edited text (line numbers then refer
    // to it).
    YAML::Node root = YAML::Load(ss.str());
    if (root.IsNull())
      root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap())
      throw InputError(path + ": the scenario is not a YAML map");
    if (overrides.policy_type || overrides.policy_file) {
      YAML::Node policy = root["policy"];
      if (!policy || !policy.IsMap())
        policy = YAML::Node(YAML::NodeType::Map);
      if (overrides.policy_type)
        policy["type"] = *overrides.policy_type;
      if (overrides.policy_type && *overrides.policy_type == "knot-path") {
        policy.remove("file");
        if (!policy["knots"])
          policy["knots"] = YAML::Load("{s: [0], delta_l_m: [0], delta_theta_deg: [0]}");
      } else if (overrides.policy_file) {
        policy["file"] = std::filesystem::absolute(*overrides.policy_file).string();
      }
      root["policy"] = policy;
    }
    if (overrides.seed)
      root["seed"] = *overrides.seed;
    for (const auto& [key, value] : overrides.set)
      setScenarioKey(root, key, value);
    YAML::Emitter out;
    out << root;
    return parseScenario(out.c_str(), path + " (with overrides)", base_dir);
  } catch (const ScenarioError& e) {
    throw InputError(e.what());
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

std::unique_ptr<DressingPolicy> makePolicy(const Scenario& scenario) {
  const PolicySpec& p = scenario.policy;
  if (p.type == PolicyType::knot_path)
    return std::make_unique<KnotPathPolicy>(p.knots, p.knot_params);
  try {
    PolicyModel model = readPolicyJson(p.file);
    if (p.type == PolicyType::dressing_coordinate) {
      auto* dc = std::get_if<DressingCoordinateModel>(&model);
      if (!dc)
        throw std::runtime_error("not a dressing-coordinate policy");
      if (p.progress_rate)
        dc->params.progress_rate = *p.progress_rate;
      if (p.s_target)
        dc->params.s_target = *p.s_target;
      return std::make_unique<DressingCoordinatePolicy>(*dc);
    }
    auto* tp = std::get_if<TpGmmPolicyModel>(&model);
    if (!tp)
      throw std::runtime_error("not a TP-GMM policy");
    return std::make_unique<TpGmmPolicy>(*tp);
  } catch (const std::exception& e) {
    throw ScenarioError(scenario.source + ": policy.file: " + p.file + ": " + e.what());
  }
}

}  // namespace armscye
