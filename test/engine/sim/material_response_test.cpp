// Material response: each measurement moves the way its material parameter says, the solver
// setting moves it too, and the calibration search finds a material back from its response.
#include "engine/sim/material_response.hpp"

#include <cstdio>

#include <gtest/gtest.h>

namespace armscye {
namespace {

// A coarse short sleeve and short holds: quick, and still far from the responses' noise.
GarmentMesh smallSleeve() {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 300;
  return makeSleeve(params, "short_rigid_sleeve");
}

MaterialResponseConfig quick() {
  MaterialResponseConfig c;
  c.hold_s = 1.0;
  c.drape_s = 0.5;
  c.drag_s = 0.6;
  return c;
}

void print(const char* what, const MaterialResponse& r) {
  std::printf("%s: elongation %.3f %%, droop %.1f mm, drag/weight %.3f\n", what,
              100.0 * r.hang_elongation, 1e3 * r.droop_m, r.drag_per_weight);
}

TEST(MaterialResponse, EachMeasurementFollowsItsParameter) {
  const GarmentMesh mesh = smallSleeve();
  const GarmentMaterial base = materialPreset(GarmentPreset::short_rigid_sleeve);
  const ClothWorldConfig cloth;
  const MaterialResponse r0 = measureMaterialResponse(mesh, base, cloth, quick());
  print("preset", r0);
  EXPECT_GT(r0.hang_elongation, 0.0);  // it stretched under its own weight
  EXPECT_GT(r0.droop_m, 0.0);          // and sank when held horizontally
  EXPECT_GT(r0.drag_per_weight, 0.0);

  GarmentMaterial soft = base;
  soft.stretch = 0.2;
  const MaterialResponse r_soft = measureMaterialResponse(mesh, soft, cloth, quick());
  print("stretch 0.2", r_soft);
  // The bending links run along the tube too and carry part of the load: a smaller change.
  EXPECT_GT(r_soft.hang_elongation, 1.1 * r0.hang_elongation);

  GarmentMaterial limp = base;
  limp.bend = 0.0;
  const MaterialResponse r_limp = measureMaterialResponse(mesh, limp, cloth, quick());
  print("bend 0", r_limp);
  EXPECT_GT(r_limp.droop_m, r0.droop_m + 0.01);

  GarmentMaterial slippery = base;
  slippery.mu_static = 0.05;
  slippery.mu_kinetic = 0.05;
  const MaterialResponse r_slip = measureMaterialResponse(mesh, slippery, cloth, quick());
  print("mu 0.05", r_slip);
  EXPECT_LT(r_slip.drag_per_weight, 0.7 * r0.drag_per_weight);
}

TEST(MaterialResponse, SolverSettingChangesTheSameMaterial) {
  const GarmentMesh mesh = smallSleeve();
  const GarmentMaterial m = materialPreset(GarmentPreset::short_rigid_sleeve);
  ClothWorldConfig fast;
  fast.dt = 1.0 / 1000.0;
  const MaterialResponse r400 = measureMaterialResponse(mesh, m, ClothWorldConfig{}, quick());
  const MaterialResponse r1000 = measureMaterialResponse(mesh, m, fast, quick());
  print("400 Hz", r400);
  print("1 kHz", r1000);
  // More corrections per second: a stiffer sleeve.
  EXPECT_LT(r1000.hang_elongation, r400.hang_elongation);
  EXPECT_GT(responseMismatch(r1000, r400), 0.1);
}

TEST(MaterialResponse, MismatchIsRelative) {
  const MaterialResponse t{0.02, 0.4, 0.6};
  EXPECT_DOUBLE_EQ(responseMismatch(t, t), 0.0);
  const MaterialResponse r{0.022, 0.4, 0.6};  // 10% off in one of three
  EXPECT_NEAR(responseMismatch(r, t), std::sqrt(0.01 / 3.0), 1e-12);
}

TEST(MaterialResponse, CalibrationFindsAMaterialBackFromItsResponse) {
  const GarmentMesh mesh = smallSleeve();
  const ClothWorldConfig cloth;
  GarmentMaterial truth = materialPreset(GarmentPreset::short_rigid_sleeve);
  truth.stretch = 0.5;
  truth.bend = 0.3;
  const MaterialResponse target = measureMaterialResponse(mesh, truth, cloth, quick());
  CalibrationConfig cc;
  cc.max_rounds = 6;
  const CalibrationResult r = calibrateMaterial(
      mesh, materialPreset(GarmentPreset::short_rigid_sleeve), cloth, target, cc, quick());
  std::printf(
      "calibration: mismatch %.3f -> %.3f in %d measurements: stretch %.2f bend %.2f "
      "\n",
      r.start_mismatch, r.mismatch, r.measurements, r.material.stretch, r.material.bend);
  EXPECT_LT(r.mismatch, 0.5 * r.start_mismatch);
  EXPECT_LT(r.mismatch, 0.1);
  EXPECT_LE(r.measurements, 1 + 6 * cc.max_rounds);
}

TEST(MaterialResponse, BadInputIsRejected) {
  const GarmentMesh mesh = smallSleeve();
  MaterialResponseConfig bad;
  bad.drag_s = 0.0;
  EXPECT_THROW(measureMaterialResponse(mesh, GarmentMaterial{}, ClothWorldConfig{}, bad),
               std::invalid_argument);
  GarmentMesh no_cuff = mesh;
  no_cuff.boundary_loops = {mesh.heldEdge()};
  no_cuff.held_loop = 0;
  EXPECT_THROW(measureMaterialResponse(no_cuff, GarmentMaterial{}, ClothWorldConfig{}),
               std::invalid_argument);
  CalibrationConfig cc;
  cc.initial_step = 0.0;
  EXPECT_THROW(
      calibrateMaterial(mesh, GarmentMaterial{}, ClothWorldConfig{}, MaterialResponse{}, cc),
      std::invalid_argument);
}

}  // namespace
}  // namespace armscye
