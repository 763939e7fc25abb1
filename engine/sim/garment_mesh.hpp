// Garment meshes: a welded triangle surface with its boundary loops and the armscye ring.
//
// A sleeve is a tapered tube in the *garment frame*: its axis is +x, the armscye seam is the ring
// at x = 0 and the cuff the ring at x = length. Around the seam a short flat annulus of shirt body
// (the flange, in the plane x = 0) widens the opening, so the mesh has two boundary loops: the
// flange's outer edge (the armscye loop, where the dressing gripper holds the shirt) and the cuff.
// Files written by exportGarmentMesh() keep the flange as a separate mesh with the material name
// "armscye", so the loader finds the ring by name; a file without the name (PLY, STL) falls back to
// the boundary loop nearest a configured grasp point.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace armscye {

/// A welded, edge-manifold triangle mesh with at least two boundary loops.
struct GarmentMesh {
  std::vector<Eigen::Vector3d> vertices;         ///< node positions [m], garment frame
  std::vector<std::array<int, 3>> triangles;     ///< vertex indices, consistently wound
  std::vector<std::uint8_t> armscye_tagged;      ///< per triangle: 1 = armscye region (flange)
  std::vector<std::vector<int>> boundary_loops;  ///< ordered vertex loops of the open edges
  int armscye_loop = -1;                         ///< index into boundary_loops
  std::string name;                              ///< preset or file name, for messages

  /// The armscye ring as ordered vertex indices (throws std::logic_error when unset).
  const std::vector<int>& armscye() const;
};

/// Geometry of a parametric sleeve. Defaults: the long rigid sleeve for the mannequin of
/// Table III (forearm 0.264 m + upper arm 0.253 m; the sleeve ends a little above the wrist).
struct SleeveParams {
  double length = 0.58;        ///< armscye seam to cuff along the axis [m]
  double r_armscye = 0.09;     ///< tube radius at the seam [m]; passes hand and elbow
  double r_cuff = 0.055;       ///< tube radius at the cuff [m]
  double flange_width = 0.03;  ///< radial width of the shirt-body annulus [m]
  int target_nodes = 1500;     ///< approximate node count; edges are near-equilateral
};

/// The paper's three garments.
enum class GarmentPreset { short_rigid_sleeve, long_rigid_sleeve, long_soft_sleeve };

/// "short_rigid_sleeve", "long_rigid_sleeve", "long_soft_sleeve".
std::string garmentPresetName(GarmentPreset preset);
/// Inverse of garmentPresetName(); throws std::invalid_argument listing the valid names.
GarmentPreset garmentPresetFromName(const std::string& name);
/// Geometry of a preset (the soft sleeve differs from the rigid one by its material only, apart
/// from a slightly narrower cuff).
SleeveParams sleeveParams(GarmentPreset preset);

/// Builds the sleeve tube and its flange. Throws std::invalid_argument on non-positive or
/// non-finite sizes, or fewer than 50 target nodes.
GarmentMesh makeSleeve(const SleeveParams& params, const std::string& name = "sleeve");

/// Options of loadGarmentMesh().
struct MeshLoadOptions {
  double weld_tolerance = 1e-5;         ///< vertices closer than this are merged [m]
  std::string armscye_tag = "armscye";  ///< mesh / material name marking the armscye region
  /// Fallback when no mesh carries the tag: the boundary loop nearest this point (garment
  /// frame [m]) is the armscye. Without a tag and without a point, loading fails.
  std::optional<Eigen::Vector3d> grasp_point;
};

/// Loads any format assimp reads, welds it and finds its loops. Errors (std::runtime_error)
/// name the file: missing or unreadable file (with assimp's message), no triangles, an edge
/// used by more than two triangles, a vertex where boundaries touch, fewer than two boundary
/// loops (closed surface or plain patch), no armscye tag and no grasp point.
GarmentMesh loadGarmentMesh(const std::string& path, const MeshLoadOptions& options = {});

/// Welds triangles given as raw vertex soup (merging vertices within `weld_tolerance`), drops
/// degenerate and duplicate triangles and unused vertices, checks manifoldness and finds the
/// boundary loops. `source` names the data in error messages. The armscye loop is found from
/// the tags (mesh.armscye_tagged, one per input triangle) or the grasp point.
GarmentMesh buildGarmentMesh(const std::vector<Eigen::Vector3d>& vertices,
                             const std::vector<std::array<int, 3>>& triangles,
                             const std::vector<std::uint8_t>& armscye_tagged,
                             const MeshLoadOptions& options, const std::string& source);

/// Every triangle edge as a (smaller, larger) vertex pair, sorted, once per triangle using it.
std::vector<std::pair<int, int>> edgeUses(const std::vector<std::array<int, 3>>& triangles);

/// The edges of a triangle list, each once, sorted.
std::vector<std::pair<int, int>> uniqueEdges(const std::vector<std::array<int, 3>>& triangles);

/// Ordered boundary loops of a triangle list (edges used by exactly one triangle). Throws
/// std::runtime_error naming `source` on an edge used by more than two triangles or a vertex
/// with more than two boundary edges.
std::vector<std::vector<int>> boundaryLoops(int vertex_count,
                                            const std::vector<std::array<int, 3>>& triangles,
                                            const std::string& source);

/// Writes the mesh with assimp's exporter; the format follows the file extension (obj, ply,
/// stl, glb, gltf, dae, ...). The flange triangles form a second mesh named and textured
/// "armscye". Throws std::runtime_error with assimp's message on failure.
void exportGarmentMesh(const GarmentMesh& mesh, const std::string& path);

/// Centroid [m] and mean radius [m] of a loop about its centroid.
Eigen::Vector3d loopCentroid(const GarmentMesh& mesh, const std::vector<int>& loop);
double loopMeanRadius(const GarmentMesh& mesh, const std::vector<int>& loop);

}  // namespace armscye
