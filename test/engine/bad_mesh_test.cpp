// Catalogue of malformed garment files for the engine's loaders: meshes through assimp and the
// material YAML. Each entry is a file text and the exact message fragment expected (file, line
// or key, what was expected); numbers are also tried as NaN, infinities and 1e999.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "engine/garment_material.hpp"
#include "engine/garment_mesh.hpp"
#include "test/bad_input_support.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

// A square tube: two rings of four vertices; the faces of object "armscye_band" carry the tag.
std::string tubeObj(const std::string& first_vertex = "1 0 0") {
  return "v " + first_vertex +
         "\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nv 1 0 1\nv 0 1 1\nv -1 0 1\nv 0 -1 1\n"
         "o armscye_band\nf 1 2 6\nf 1 6 5\n"
         "o body\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
}

TEST(BadInputs, GarmentMesh) {
  std::vector<BadInput> cases = {
      {"empty.obj", "", "{F}: assimp could not read the mesh: "},
      {"garbage.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 99999999\nproperty float "
       "x\nend_header\n",
       "{F}:3: PLY element 'vertex' declares 99999999 entries, more than the file's 88 bytes hold"},
      {"ply_no_name.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float\nend_header\n",
       "{F}:4: malformed PLY header line 'property float' (expected ply, format, comment, element "
       "NAME COUNT, property TYPE NAME, property list TYPE TYPE NAME or end_header)"},
      {"ply_list_count.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n0 1 0\n5555555555555555 0 1 2\n",
       "{F}: PLY list count '5555555555555555' is not a count the file can hold"},
      {"ply_no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n",
       "{F}: PLY header without end_header"},
      {"points_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n",
       "{F}: assimp could not read the mesh: Validation failed: Mesh  contains no faces"},
      {"closed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
       "{F}: a sleeve needs at least 2 boundary loops (armscye and cuff), found 0 (closed "
       "surface)"},
      {"patch.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
       "{F}: a sleeve needs at least 2 boundary loops (armscye and cuff), found 1"},
      {"fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 2 5\n",
       "{F}: non-manifold mesh, edge between welded vertices 0 and 1 is used by 3 triangles"},
      {"degenerate.obj", "v 0 0 0\nv 1 0 0\nf 1 2 2\nf 1 1 1\n", "{F}: no triangles"},
      {"untagged.obj", replaceAll(tubeObj(), "armscye_band", "band"),
       "{F}: no triangle carries the armscye tag 'armscye' and no grasp point is configured"},
  };
  for (const std::string& v : std::vector<std::string>{"nan", "inf", "-inf", "1e999"}) {
    cases.push_back(
        {"vertex_" + v + ".obj", tubeObj(v + " 0 0"), "{F}: non-finite vertex position"});
  }
  cases.push_back({"vertex_far.obj", tubeObj("1e12 0 0"),
                   "{F}: vertex coordinate beyond 1e6 m (expected metres)"});
  expectAllRejected<std::runtime_error>("garment_mesh", cases,
                                        [](const std::string& p) { (void)loadGarmentMesh(p); });
  // The valid tube loads: the catalogue fails for the reasons named, not for any file.
  const fs::path ok = fs::path(ARMSCYE_BINARY_DIR) / "test-tmp" / "bad_inputs" / "tube.obj";
  std::ofstream(ok) << tubeObj();
  EXPECT_EQ(loadGarmentMesh(ok.string()).boundary_loops.size(), 2u);
  // Quads are fanned into two triangles each: the same tube as quads loads the same.
  const fs::path quads = ok.parent_path() / "tube_quads.obj";
  std::ofstream(quads) << "v 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nv 1 0 1\nv 0 1 1\nv -1 0 1\n"
                          "v 0 -1 1\no armscye_band\nf 1 2 6 5\no body\nf 2 3 7 6\nf 3 4 8 7\n"
                          "f 4 1 5 8\n";
  const GarmentMesh q = loadGarmentMesh(quads.string());
  EXPECT_EQ(q.triangles.size(), 8u);
  EXPECT_EQ(q.boundary_loops.size(), 2u);
  try {
    (void)loadGarmentMesh((ok.parent_path() / "missing.obj").string());
    ADD_FAILURE() << "a missing file loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.obj: garment mesh file not found"),
              std::string::npos)
        << e.what();
  }
}

TEST(BadInputs, GarmentMaterial) {
  std::vector<BadInput> cases = {
      {"list.yaml", "- a\n- b\n", "{F}: expected a map of material names to materials"},
      {"malformed.yaml", "sleeve: {stretch: 0.5\n", "{F}:2:1: malformed YAML: "},
      {"not_a_map.yaml", "sleeve: 3\n", "{F}:1:1: material 'sleeve': expected a map of keys"},
      {"unknown_key.yaml", "sleeve:\n  stiffness: 0.5\n",
       "{F}:2:3: material 'sleeve': unknown key 'stiffness'"},
      {"word.yaml", "sleeve:\n  bend: soft\n",
       "{F}:2:9: key 'bend': expected a number, got 'soft'"},
      {"list_value.yaml", "sleeve:\n  mass: [1, 2]\n", "{F}:2:9: key 'mass': expected a number"},
      {"range.yaml", "sleeve:\n  friction: 1.5\n",
       "{F}:2:13: key 'friction': value 1.5 out of range [0, 1]"},
      {"stretch_zero.yaml", "sleeve:\n  stretch: 0\n",
       "{F}:2:12: key 'stretch': value 0 out of range (0, 1]"},
      {"int.yaml", "sleeve:\n  bending_distance: 2.5\n",
       "{F}:2:21: key 'bending_distance': expected an integer, got '2.5'"},
      {"twice.yaml", "sleeve: {mass: 0.1}\nsleeve: {mass: 0.2}\n",
       "{F}:2:1: material 'sleeve' defined twice"},
      {"map_name.yaml", "? [a, b]\n: {mass: 0.1}\n", "{F}:1:3: expected a material name"},
  };
  // YAML spells the non-finite floats .nan / .inf; plain nan and 1e999 are no double either.
  for (const std::string& v : std::vector<std::string>{".nan", ".NaN", ".inf", "-.inf", ".Inf"}) {
    cases.push_back({"mass_" + v + ".yaml", "sleeve:\n  mass: " + v + "\n",
                     "{F}:2:9: key 'mass': value must be finite"});
  }
  for (const std::string& v : std::vector<std::string>{"nan", "inf", "1e999", "-1e999"}) {
    cases.push_back({"damping_" + v + ".yaml", "sleeve:\n  damping: " + v + "\n",
                     "{F}:2:12: key 'damping': expected a number, got '" + v + "'"});
  }
  expectAllRejected<std::runtime_error>("garment_material", cases,
                                        [](const std::string& p) { (void)loadMaterialMap(p); });
}

}  // namespace
}  // namespace armscye
