// What the material response and calibration tests share: a coarse short sleeve, short holds and
// loads (quick, and still far from the responses' noise), and a wall-clock timer for their logs.
#pragma once

#include <chrono>

#include "engine/sim/dressing_scene.hpp"
#include "engine/sim/material_response.hpp"

namespace armscye::material_test {

/// The short rigid sleeve at about 300 nodes.
inline GarmentMesh smallSleeve() {
  SleeveParams params = sleeveParams(GarmentPreset::short_rigid_sleeve);
  params.target_nodes = 300;
  return makeSleeve(params, "short_rigid_sleeve");
}

/// Short holds for the sleeve's hang, drape and drag.
inline MaterialResponseConfig quick() {
  MaterialResponseConfig c;
  c.hold_s = 1.0;
  c.drape_s = 0.5;
  c.drag_s = 0.6;
  return c;
}

/// Two loads and short holds for the strip tests: the strips settle within a few tenths of a second
/// under the material's damping.
inline FabricTestConfig quickFabric() {
  FabricTestConfig c;
  c.line_loads = {3.0, 30.0};
  c.ramp_s = 0.3;
  c.hold_s = 0.7;
  c.cantilever_hold_s = 1.0;
  c.bisections = 5;
  return c;
}

/// Wall-clock seconds since `t0`.
inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace armscye::material_test
