#include "engine/sim/garment_material.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/io/number_text.hpp"
#include "engine/io/yaml_reader.hpp"

namespace armscye {

namespace {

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

// A number in (0, hi].
double positive(YamlSection& s, const std::string& key, double value, double hi) {
  const double v = s.number(key, value);
  if (!(v > 0.0 && v <= hi)) {
    std::ostringstream os;
    os << "expected a number in (0, " << hi << "], got " << v;
    s.fail(key, os.str());
  }
  return v;
}

}  // namespace

double dampingPerStep(double damping, double dt_s) {
  // At the reference step itself, the value as given (pow would round it).
  if (dt_s == kDampingReferenceStep_s)
    return damping;
  return 1.0 - std::pow(1.0 - damping, dt_s / kDampingReferenceStep_s);
}

GarmentMaterial materialPreset(GarmentPreset preset) {
  GarmentMaterial m;
  switch (preset) {
    // Each a real fabric (assets/garments/materials.yaml has the measurements and sources),
    // calibrated at the scene's 1250 nodes (grid 15.6 mm long, 12.2 mm short), 1/1600 s and 5
    // iterations; the mass is the areal density times the area of sleeve and shirt body (the
    // size-15 dress shirt of garment_mesh.hpp: 0.303 m^2 long, 0.192 m^2 short).
    case GarmentPreset::short_rigid_sleeve:  // woven cotton shirting, 175 g/m^2
      m.stretch = 1.0;
      m.bend = 0.0391;
      m.mass = 0.0335;
      break;
    case GarmentPreset::long_rigid_sleeve:  // woven cotton shirting, 175 g/m^2
      break;
    case GarmentPreset::long_soft_sleeve:
      // Cotton single jersey, 162 g/m^2: bends far more easily than the shirting (bending
      // length 11.9 mm against 18.1 mm); the fit's smallest bend above 0 (1/128) still leaves
      // it at 14.3 mm. Same cotton-on-skin friction: the measurement does not separate knits
      // from wovens.
      m.stretch = 0.8367;
      m.bend = 0.0078;
      m.damping = 0.03;
      m.mass = 0.0491;
      break;
  }
  return m;
}

void validateMaterial(const GarmentMaterial& m, const std::string& context) {
  checkRange(m.stretch, 0.0, 1.0, true, context, "stretch");
  checkRange(m.bend, 0.0, 1.0, false, context, "bend");
  checkRange(m.bending_distance, 2.0, 4.0, false, context, "bending_distance");
  checkRange(m.bending_rigidity, 0.0, 0.01, false, context, "bending_rigidity");
  checkRange(m.tether_strain, 0.0, 1.0, false, context, "tether_strain");
  checkRange(m.damping, 0.0, 0.999, false, context, "damping");
  checkRange(m.mu_static, 0.0, kCoulombMuMax, false, context, "mu_static");
  checkRange(m.mu_kinetic, 0.0, kCoulombMuMax, false, context, "mu_kinetic");
  if (m.mu_kinetic > m.mu_static)
    throw std::runtime_error(context + ": mu_kinetic (" + std::to_string(m.mu_kinetic) +
                             ") must not exceed mu_static (" + std::to_string(m.mu_static) + ")");
  checkRange(m.mass, 0.0, 10.0, true, context, "mass");
  checkRange(m.margin, 0.0, 0.05, true, context, "margin");
}

void readCoulombFriction(YamlSection& s, GarmentMaterial& m) {
  if (s.has("friction"))
    s.fail("friction",
           "is gone: it was Bullet's per-step velocity factor kDF; give the Coulomb "
           "coefficients mu_static and mu_kinetic of the cloth on skin instead");
  m.mu_static = s.number("mu_static", m.mu_static, 0.0, kCoulombMuMax);
  m.mu_kinetic = s.number("mu_kinetic", m.mu_kinetic, 0.0, kCoulombMuMax);
  if (m.mu_kinetic > m.mu_static)
    s.fail("mu_kinetic", "expected at most mu_static (" + fixedText(m.mu_static, 3) + ")");
}

namespace {

// The fabric keys of one material's section (see parseFabricTargets).
FabricTargets readFabric(YamlSection& s) {
  FabricTargets f;
  f.fabric = s.string("fabric", "");
  if (s.has("measured")) {
    YamlSection m = s.sub("measured");
    f.areal_density = positive(m, "areal_density_kg_m2", 0.0, 5.0);
    f.emt = positive(m, "emt", 0.0, 5.0);
    f.bending_rigidity = positive(m, "bending_rigidity_Nm", 0.0, 1.0);
    m.finish();
  }
  return f;
}

struct MaterialFile {
  std::map<std::string, GarmentMaterial> materials;
  std::map<std::string, FabricTargets> fabrics;
};

MaterialFile parseMaterialFile(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = parseYaml(yaml_text, source);
  if (!root.IsMap())
    throw InputError(source + ": expected a map of material names to materials");
  YamlSection top(root, source, "");  // rejects a name defined twice
  MaterialFile out;
  for (const auto& entry : root) {
    const std::string name = entry.first.Scalar();
    // A list or map as key would read as the material "" (Scalar() of a non-scalar).
    if (!entry.first.IsScalar() || name.empty())
      top.fail(entry.first, "material", "expected a material name");
    YamlSection s = top.sub(name);
    if (!entry.second.IsMap())
      s.fail(entry.second, name, "expected a map of keys");
    GarmentMaterial m;
    m.stretch = positive(s, "stretch", m.stretch, 1.0);
    m.bend = s.number("bend", m.bend, 0.0, 1.0);
    m.bending_distance = s.integer("bending_distance", m.bending_distance, 2, 4);
    m.bending_rigidity = s.number("bending_rigidity", m.bending_rigidity, 0.0, 0.01);
    m.tether_strain = s.number("tether_strain", m.tether_strain, 0.0, 1.0);
    m.damping = s.number("damping", m.damping, 0.0, 0.999);
    readCoulombFriction(s, m);
    m.mass = positive(s, "mass", m.mass, 10.0);
    m.margin = positive(s, "margin", m.margin, 0.05);
    out.fabrics.emplace(name, readFabric(s));
    s.finish();
    out.materials.emplace(name, m);
  }
  return out;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot open material file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::map<std::string, GarmentMaterial> parseMaterialMap(const std::string& yaml_text,
                                                        const std::string& source) {
  return parseMaterialFile(yaml_text, source).materials;
}

std::map<std::string, FabricTargets> parseFabricTargets(const std::string& yaml_text,
                                                        const std::string& source) {
  return parseMaterialFile(yaml_text, source).fabrics;
}

std::map<std::string, FabricTargets> loadFabricTargets(const std::string& path) {
  return parseFabricTargets(readText(path), path);
}

std::map<std::string, GarmentMaterial> loadMaterialMap(const std::string& path) {
  return parseMaterialMap(readText(path), path);
}

}  // namespace armscye
