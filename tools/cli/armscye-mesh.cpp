// armscye-mesh: writes a parametric garment (one of the three presets) with assimp's exporter.
//   armscye-mesh --preset long_rigid_sleeve --out long_rigid_sleeve.obj [--nodes 1500]
// The format follows the extension (obj, ply, stl, glb, gltf, dae, ...). The shirt body round the
// armscye is written as a separate mesh with the material "armscye" where the format keeps names.
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "engine/io/cli_support.hpp"

#include "engine/sim/garment_mesh.hpp"

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Generate a sleeve garment mesh and write it with assimp"};
  std::string preset;
  std::string out;
  int nodes = 0;
  app.add_option("--preset", preset, "short_rigid_sleeve | long_rigid_sleeve | long_soft_sleeve")
      ->required();
  app.add_option("--out", out, "output file; the extension picks the format")->required();
  app.add_option("--nodes", nodes, "approximate node count (default: the preset's)")
      ->check(CLI::Range(50, 200000));
  if (const int rc = armscye::parseCli(app, argc, argv); rc >= 0) {
    return rc;
  }
  try {
    armscye::SleeveParams params = armscye::sleeveParams(armscye::garmentPresetFromName(preset));
    if (nodes > 0) {
      params.target_nodes = nodes;
    }
    const armscye::GarmentMesh mesh = armscye::makeSleeve(params, preset);
    armscye::exportGarmentMesh(mesh, out);
    std::cout << out << ": " << mesh.vertices.size() << " nodes, " << mesh.triangles.size()
              << " triangles, " << mesh.boundary_loops.size() << " boundary loops, armscye seam "
              << mesh.seamRing().size() << " nodes, mean radius "
              << armscye::loopMeanRadius(mesh, mesh.seamRing()) << " m, held edge "
              << armscye::loopMeanRadius(mesh, mesh.heldEdge()) << " m\n";
  } catch (const std::exception& e) {
    std::cerr << "armscye-mesh: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
