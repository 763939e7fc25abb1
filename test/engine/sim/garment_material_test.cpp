// Garment materials: presets, the shipped materials.yaml, and loader errors with file:line:key.
#include "engine/sim/garment_material.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace armscye {
namespace {

template <typename F>
void expectError(F f, const std::vector<std::string>& pieces) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    for (const auto& p : pieces) {
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    }
  }
}

std::string garmentAsset(const std::string& file) {
  return std::string(ARMSCYE_SOURCE_DIR) + "/assets/garments/" + file;
}

// Every field of two materials, `name` in the messages.
void expectSameMaterial(const GarmentMaterial& a, const GarmentMaterial& b,
                        const std::string& name) {
  EXPECT_DOUBLE_EQ(a.stretch, b.stretch) << name;
  EXPECT_DOUBLE_EQ(a.bend, b.bend) << name;
  EXPECT_EQ(a.bending_distance, b.bending_distance) << name;
  EXPECT_DOUBLE_EQ(a.bending_rigidity, b.bending_rigidity) << name;
  EXPECT_DOUBLE_EQ(a.tether_strain, b.tether_strain) << name;
  EXPECT_DOUBLE_EQ(a.damping, b.damping) << name;
  EXPECT_DOUBLE_EQ(a.mu_static, b.mu_static) << name;
  EXPECT_DOUBLE_EQ(a.mu_kinetic, b.mu_kinetic) << name;
  EXPECT_DOUBLE_EQ(a.mass, b.mass) << name;
  EXPECT_DOUBLE_EQ(a.margin, b.margin) << name;
}

TEST(GarmentMaterial, ShippedFileMatchesPresets) {
  const auto map = loadMaterialMap(garmentAsset("materials.yaml"));
  ASSERT_EQ(map.size(), 3u);
  for (GarmentPreset preset : {GarmentPreset::short_rigid_sleeve, GarmentPreset::long_rigid_sleeve,
                               GarmentPreset::long_soft_sleeve}) {
    const std::string name = garmentPresetName(preset);
    ASSERT_EQ(map.count(name), 1u) << name;
    expectSameMaterial(map.at(name), materialPreset(preset), name);
  }
  // The soft sleeve (jersey) bends more easily than the rigid one (shirting); their measured
  // EMT is about the same (9.4 % and 9.1 %), so their stretch parameters are too.
  EXPECT_LT(map.at("long_soft_sleeve").bend, map.at("long_rigid_sleeve").bend);
}

// The plate-bending variants: the same garments and fabrics, bending by rigidity instead of links.
TEST(GarmentMaterial, PlateFileNamesTheSameFabricsWithPlateBending) {
  const auto plate = loadMaterialMap(garmentAsset("materials_plate.yaml"));
  const auto plate_fabrics = loadFabricTargets(garmentAsset("materials_plate.yaml"));
  const auto fabrics = loadFabricTargets(garmentAsset("materials.yaml"));
  ASSERT_EQ(plate.size(), 3u);
  for (const auto& [name, m] : plate) {
    ASSERT_EQ(fabrics.count(name), 1u) << name;
    EXPECT_EQ(m.bend, 0.0) << name;
    // Fitted on the scene's coarse grid: above the measured B, within a few times it.
    const double B = fabrics.at(name).bending_rigidity;
    EXPECT_GT(m.bending_rigidity, B) << name;
    EXPECT_LT(m.bending_rigidity, 4.0 * B) << name;
    EXPECT_EQ(plate_fabrics.at(name).fabric, fabrics.at(name).fabric) << name;
    EXPECT_DOUBLE_EQ(plate_fabrics.at(name).bending_rigidity, B) << name;
    EXPECT_DOUBLE_EQ(m.mass, materialPreset(garmentPresetFromName(name)).mass) << name;
  }
}

// The tethered variants: materials.yaml's garments, each capped at its fabric's measured EMT.
TEST(GarmentMaterial, TethersFileIsThePresetsCappedAtTheirFabricsEmt) {
  const auto tethered = loadMaterialMap(garmentAsset("materials_tethers.yaml"));
  const auto plain = loadMaterialMap(garmentAsset("materials.yaml"));
  const auto fabrics = loadFabricTargets(garmentAsset("materials.yaml"));
  ASSERT_EQ(tethered.size(), 3u);
  for (const auto& [name, m] : tethered) {
    ASSERT_EQ(plain.count(name), 1u) << name;
    EXPECT_DOUBLE_EQ(m.tether_strain, fabrics.at(name).emt) << name;
    EXPECT_EQ(plain.at(name).tether_strain, 0.0) << name;  // the presets have none
    // Everything else is the preset's.
    GarmentMaterial untethered = m;
    untethered.tether_strain = 0.0;
    expectSameMaterial(untethered, plain.at(name), name);
  }
}

TEST(GarmentMaterial, MissingKeysKeepDefaults) {
  const auto map = parseMaterialMap("cotton:\n  mass: 0.1\n", "inline");
  EXPECT_DOUBLE_EQ(map.at("cotton").mass, 0.1);
  EXPECT_DOUBLE_EQ(map.at("cotton").stretch, GarmentMaterial{}.stretch);
  EXPECT_EQ(map.at("cotton").bending_rigidity, 0.0);  // no plate bending unless asked
  const auto plate = parseMaterialMap("cotton:\n  bend: 0\n  bending_rigidity: 2.3e-5\n", "inline");
  EXPECT_DOUBLE_EQ(plate.at("cotton").bending_rigidity, 2.3e-5);
  EXPECT_EQ(map.at("cotton").tether_strain, 0.0);  // no tethers unless asked
  EXPECT_DOUBLE_EQ(parseMaterialMap("c:\n  tether_strain: 0.09\n", "inline").at("c").tether_strain,
                   0.09);
}

TEST(GarmentMaterial, ErrorsNameFileLineAndKey) {
  expectError([] { parseMaterialMap("a:\n  stretch: 0.5\n  strech: 0.5\n", "m.yaml"); },
              {"m.yaml:3:", "a.strech: unknown key"});
  expectError([] { parseMaterialMap("a:\n  mass: heavy\n", "m.yaml"); },
              {"m.yaml:2:", "a.mass", "expected a number"});
  expectError([] { parseMaterialMap("a:\n  mu_static: .nan\n", "m.yaml"); },
              {"m.yaml:2:", "a.mu_static", "finite"});
  expectError([] { parseMaterialMap("a:\n  stretch: 1.5\n", "m.yaml"); },
              {"m.yaml:2:", "a.stretch", "expected a number in (0, 1]"});
  expectError([] { parseMaterialMap("a:\n  bending_distance: 2.5\n", "m.yaml"); },
              {"m.yaml:2:", "a.bending_distance", "integer"});
  expectError([] { parseMaterialMap("a:\n  mass: [1, 2]\n", "m.yaml"); }, {"m.yaml:2:", "a.mass"});
  expectError([] { parseMaterialMap("a:\n  bending_rigidity: -1e-5\n", "m.yaml"); },
              {"m.yaml:2:", "a.bending_rigidity"});
  expectError([] { parseMaterialMap("a:\n  tether_strain: 1.5\n", "m.yaml"); },
              {"m.yaml:2:", "a.tether_strain", "[0, 1]"});
  expectError([] { parseMaterialMap("a: [\n", "m.yaml"); }, {"m.yaml:", "malformed"});
  expectError([] { parseMaterialMap("- 1\n- 2\n", "m.yaml"); }, {"m.yaml", "map"});
  expectError([] { loadMaterialMap("no/such/materials.yaml"); },
              {"no/such/materials.yaml", "cannot open"});
}

TEST(GarmentMaterial, FabricTargetsAreReadBesideTheMaterial) {
  const std::string yaml =
      "shirt:\n  fabric: cotton shirting\n  measured:\n    areal_density_kg_m2: 0.175\n"
      "    emt: 0.0914\n    bending_rigidity_Nm: 1.0e-5\n  stretch: 0.7\nplain:\n  mass: 0.1\n";
  const auto fabrics = parseFabricTargets(yaml, "m.yaml");
  EXPECT_EQ(fabrics.at("shirt").fabric, "cotton shirting");
  EXPECT_DOUBLE_EQ(fabrics.at("shirt").areal_density, 0.175);
  EXPECT_DOUBLE_EQ(fabrics.at("shirt").emt, 0.0914);
  EXPECT_DOUBLE_EQ(fabrics.at("shirt").bending_rigidity, 1.0e-5);
  EXPECT_DOUBLE_EQ(parseMaterialMap(yaml, "m.yaml").at("shirt").stretch, 0.7);
  EXPECT_DOUBLE_EQ(fabrics.at("plain").emt, 0.0);  // none given
  expectError([] { parseFabricTargets("a:\n  measured:\n    emt: 0.1\n", "m.yaml"); },
              {"m.yaml:", "a.measured.areal_density_kg_m2", "expected a number in (0, 5]"});
  expectError(
      [] {
        parseMaterialMap(
            "a:\n  measured: {areal_density_kg_m2: 0.1, emt: 0.1, bending_rigidity_Nm: 1e-5, "
            "cdl: 1}\n",
            "m.yaml");
      },
      {"m.yaml:2:", "a.measured.cdl: unknown key"});
  // The shipped presets each name a fabric with its measurements.
  const auto shipped =
      loadFabricTargets(std::string(ARMSCYE_SOURCE_DIR) + "/assets/garments/materials.yaml");
  for (const auto& [name, f] : shipped) {
    EXPECT_FALSE(f.fabric.empty()) << name;
    EXPECT_GT(f.areal_density, 0.0) << name;
  }
}

TEST(GarmentMaterial, ValidateRejectsOutOfRange) {
  GarmentMaterial m;
  m.mass = 0.0;
  EXPECT_THROW(validateMaterial(m, "test"), std::runtime_error);
  m = GarmentMaterial{};
  m.bending_rigidity = 0.5;  // N m: a steel sheet, not a fabric
  EXPECT_THROW(validateMaterial(m, "test"), std::runtime_error);
  m = GarmentMaterial{};
  EXPECT_NO_THROW(validateMaterial(m, "test"));
}

// The damping is a rate: the same velocity decay per second at every cloth step, exactly the
// given fraction at 1/400 s.
TEST(GarmentMaterial, DampingIsTheSameDecayPerSecondAtEveryStep) {
  EXPECT_EQ(dampingPerStep(0.02, 1.0 / 400.0), 0.02);
  EXPECT_EQ(dampingPerStep(0.0, 1.0 / 3200.0), 0.0);
  // Eight steps of 1/3200 s remove what one of 1/400 s does: 1 - 0.98^(1/8) each.
  const double k = dampingPerStep(0.02, 1.0 / 3200.0);
  EXPECT_NEAR(k, 0.0025221524, 1e-9);
  EXPECT_NEAR(std::pow(1.0 - k, 8.0), 0.98, 1e-12);
  // a longer step removes more per step, never all of it
  EXPECT_NEAR(dampingPerStep(0.02, 1.0 / 200.0), 1.0 - 0.98 * 0.98, 1e-12);
  EXPECT_LT(dampingPerStep(0.9, 0.01), 1.0);
  for (double dt : {1.0 / 800.0, 1.0 / 1600.0, 1e-3})
    EXPECT_NEAR(std::log(1.0 - dampingPerStep(0.03, dt)) / dt, std::log(0.97) * 400.0, 1e-9) << dt;
}

}  // namespace
}  // namespace armscye
