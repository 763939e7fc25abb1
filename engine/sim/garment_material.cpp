#include "engine/sim/garment_material.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace armscye {

namespace {

std::string where(const std::string& source, const YAML::Mark& mark) {
  // yaml-cpp marks are 0-based; editors count from 1.
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

double readDouble(const YAML::Node& node, const std::string& at, const std::string& key) {
  if (!node.IsScalar()) {
    throw std::runtime_error(at + ": key '" + key + "': expected a number");
  }
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(at + ": key '" + key + "': expected a number, got '" + node.Scalar() +
                             "'");
  }
  if (!std::isfinite(v)) {
    throw std::runtime_error(at + ": key '" + key + "': value must be finite");
  }
  return v;
}

int readInt(const YAML::Node& node, const std::string& at, const std::string& key) {
  if (!node.IsScalar()) {
    throw std::runtime_error(at + ": key '" + key + "': expected an integer");
  }
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(at + ": key '" + key + "': expected an integer, got '" +
                             node.Scalar() + "'");
  }
}

void checkRange(double v, double lo, double hi, bool lo_open, const std::string& at,
                const std::string& key) {
  const bool ok = (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok) {
    std::ostringstream os;
    os << at << ": key '" << key << "': value " << v << " out of range " << (lo_open ? "(" : "[")
       << lo << ", " << hi << "]";
    throw std::runtime_error(os.str());
  }
}

}  // namespace

GarmentMaterial materialPreset(GarmentPreset preset) {
  GarmentMaterial m;
  switch (preset) {
    case GarmentPreset::short_rigid_sleeve:
      m.mass = 0.04;  // half the cloth of the long sleeve
      break;
    case GarmentPreset::long_rigid_sleeve:
      break;
    case GarmentPreset::long_soft_sleeve:
      // Knit: stretches, barely resists bending, grips skin more.
      m.stretch = 0.4;
      m.bend = 0.05;
      m.damping = 0.03;
      m.friction = 0.8;
      m.mass = 0.06;
      break;
  }
  return m;
}

void validateMaterial(const GarmentMaterial& m, const std::string& context) {
  checkRange(m.stretch, 0.0, 1.0, true, context, "stretch");
  checkRange(m.bend, 0.0, 1.0, false, context, "bend");
  checkRange(m.bending_distance, 2.0, 4.0, false, context, "bending_distance");
  checkRange(m.damping, 0.0, 0.999, false, context, "damping");
  checkRange(m.friction, 0.0, 1.0, false, context, "friction");
  checkRange(m.mass, 0.0, 10.0, true, context, "mass");
  checkRange(m.margin, 0.0, 0.05, true, context, "margin");
}

std::map<std::string, GarmentMaterial> parseMaterialMap(const std::string& yaml_text,
                                                        const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(where(source, e.mark) + ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    throw std::runtime_error(source + ": expected a map of material names to materials");
  }
  std::map<std::string, GarmentMaterial> out;
  for (const auto& entry : root) {
    const std::string name = entry.first.Scalar();
    const std::string at_name = where(source, entry.first.Mark());
    // A list or map as key would read as the material "" (Scalar() of a non-scalar).
    if (!entry.first.IsScalar() || name.empty()) {
      throw std::runtime_error(at_name + ": expected a material name");
    }
    if (!entry.second.IsMap()) {
      throw std::runtime_error(at_name + ": material '" + name + "': expected a map of keys");
    }
    if (out.count(name) != 0) {
      throw std::runtime_error(at_name + ": material '" + name + "' defined twice");
    }
    GarmentMaterial m;
    for (const auto& kv : entry.second) {
      const std::string key = kv.first.Scalar();
      const std::string at = where(source, kv.second.Mark());
      if (key == "stretch") {
        m.stretch = readDouble(kv.second, at, key);
        checkRange(m.stretch, 0.0, 1.0, true, at, key);
      } else if (key == "bend") {
        m.bend = readDouble(kv.second, at, key);
        checkRange(m.bend, 0.0, 1.0, false, at, key);
      } else if (key == "bending_distance") {
        m.bending_distance = readInt(kv.second, at, key);
        checkRange(m.bending_distance, 2.0, 4.0, false, at, key);
      } else if (key == "damping") {
        m.damping = readDouble(kv.second, at, key);
        checkRange(m.damping, 0.0, 0.999, false, at, key);
      } else if (key == "friction") {
        m.friction = readDouble(kv.second, at, key);
        checkRange(m.friction, 0.0, 1.0, false, at, key);
      } else if (key == "mass") {
        m.mass = readDouble(kv.second, at, key);
        checkRange(m.mass, 0.0, 10.0, true, at, key);
      } else if (key == "margin") {
        m.margin = readDouble(kv.second, at, key);
        checkRange(m.margin, 0.0, 0.05, true, at, key);
      } else {
        throw std::runtime_error(where(source, kv.first.Mark()) + ": material '" + name +
                                 "': unknown key '" + key +
                                 "' (expected stretch, bend, bending_distance, damping, "
                                 "friction, mass, margin)");
      }
    }
    out.emplace(name, m);
  }
  return out;
}

std::map<std::string, GarmentMaterial> loadMaterialMap(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ": cannot open material file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parseMaterialMap(ss.str(), path);
}

}  // namespace armscye
