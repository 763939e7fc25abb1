// From a garment file's coordinates to the garment frame. CAD tools and scanners write meshes in
// millimetres or centimetres and with the sleeve along any axis; the twin wants metres, the
// sleeve along +x from the armscye (x = 0) to the cuff. The scenario says how the file is
// written (garment.unit or garment.scale, garment.axis); the loaded vertex positions are scaled
// and turned once, right after loading, and the result is checked for a plausible sleeve (a
// wrong unit otherwise surfaces only as "robot D cannot reach ...").
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/sim/garment_mesh.hpp"

namespace armscye {

/// How a garment file is written. Defaults: metres, sleeve along +x (what exportGarmentMesh
/// writes).
struct GarmentFileFrame {
  double scale = 1.0;      ///< metres per file unit: m 1, cm 0.01, mm 0.001
  std::string axis = "x";  ///< the sleeve's axis in the file, armscye to cuff: [-]x, [-]y, [-]z
};

/// Metres per unit of "m", "cm" or "mm"; throws std::invalid_argument otherwise.
double garmentUnitScale(const std::string& unit);

/// The rotation G_R_F taking file directions to the garment frame: `axis` becomes +x by a
/// cyclic turn of the axes (y: y->x, z->y, x->z; z: z->x, x->y, y->z), a negative axis then a
/// half turn about z. Throws std::invalid_argument on another text.
Eigen::Matrix3d garmentAxisRotation(const std::string& axis);

/// A file point [file units] in the garment frame [m], and back.
Eigen::Vector3d toGarmentFrame(const GarmentFileFrame& frame, const Eigen::Vector3d& F_p);
Eigen::Vector3d toFileFrame(const GarmentFileFrame& frame, const Eigen::Vector3d& G_p);

/// Warnings for a garment (garment frame) that does not look like a sleeve: longer than 2 m or
/// shorter than 10 cm along its axis, its armscye seam not facing +x (the sleeve along another
/// axis), or the seam's centre more than 5 cm from the origin; each names `source`, what was found,
/// what was expected and the scenario key that fixes it. Empty for a plausible sleeve.
std::vector<std::string> garmentSizeWarnings(const GarmentMesh& mesh, const std::string& source);

/// loadGarmentMesh() of a file written in `frame`: the weld tolerance and the armscye fallback
/// point are taken into file units, the vertices brought into the garment frame. The warnings
/// of garmentSizeWarnings() go to `warnings`, or to stderr ("warning: ...") when it is null.
GarmentMesh loadGarmentFile(const std::string& path, const MeshLoadOptions& options,
                            const GarmentFileFrame& frame,
                            std::vector<std::string>* warnings = nullptr);

}  // namespace armscye
