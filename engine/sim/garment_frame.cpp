#include "engine/sim/garment_frame.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace armscye {
namespace {

std::string metres(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v << " m";
  return os.str();
}

}  // namespace

double garmentUnitScale(const std::string& unit) {
  if (unit == "m")
    return 1.0;
  if (unit == "cm")
    return 0.01;
  if (unit == "mm")
    return 0.001;
  throw std::invalid_argument("garment unit '" + unit + "': expected m, cm or mm");
}

Eigen::Matrix3d garmentAxisRotation(const std::string& axis) {
  const bool negative = !axis.empty() && axis.front() == '-';
  const std::string a = negative ? axis.substr(1) : axis;
  // Rows: which file axis each garment axis reads.
  Eigen::Matrix3d G_R_F;
  if (a == "x")
    G_R_F << 1, 0, 0, 0, 1, 0, 0, 0, 1;
  else if (a == "y")
    G_R_F << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  else if (a == "z")
    G_R_F << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  else
    throw std::invalid_argument("garment axis '" + axis + "': expected x, y, z, -x, -y or -z");
  if (negative)  // a half turn about the garment's z: +x points from the armscye to the cuff
    G_R_F.topRows<2>() *= -1.0;
  return G_R_F;
}

Eigen::Vector3d toGarmentFrame(const GarmentFileFrame& frame, const Eigen::Vector3d& F_p) {
  return frame.scale * (garmentAxisRotation(frame.axis) * F_p);
}

Eigen::Vector3d toFileFrame(const GarmentFileFrame& frame, const Eigen::Vector3d& G_p) {
  return garmentAxisRotation(frame.axis).transpose() * G_p / frame.scale;
}

std::vector<std::string> garmentSizeWarnings(const GarmentMesh& mesh, const std::string& source) {
  std::vector<std::string> out;
  if (mesh.vertices.empty())
    return out;
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double length = (hi - lo).x();
  const std::string units =
      " (a sleeve is 0.1 to 2 m long): is the file in other units? set garment.unit (m, cm, mm) "
      "or garment.scale (metres per file unit)";
  if (length > 2.0 || length < 0.1)
    out.push_back(source + ": the sleeve is " + metres(length) + " long along its axis" + units);
  // The seam ring lies across the sleeve: its normal (Newell's) is the sleeve's axis.
  if (mesh.seam.size() >= 3) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < mesh.seam.size(); ++i) {
      const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(mesh.seam[i])];
      const Eigen::Vector3d& b =
          mesh.vertices[static_cast<std::size_t>(mesh.seam[(i + 1) % mesh.seam.size()])];
      n += a.cross(b);
    }
    if (n.norm() > 0.0 && std::abs(n.normalized().x()) < 0.7) {
      std::ostringstream os;
      os.precision(2);
      const Eigen::Vector3d u = n.normalized();
      os << source << ": the armscye seam faces (" << u.x() << ", " << u.y() << ", " << u.z()
         << ") in the garment frame, not the sleeve axis +x: is the sleeve along another axis "
            "of the file? set garment.axis (x, y, z, -x, -y, -z: armscye to cuff)";
      out.push_back(os.str());
    }
  }
  if (!mesh.seam.empty()) {
    const Eigen::Vector3d c = loopCentroid(mesh, mesh.seam);
    if (c.norm() > 0.05) {
      std::ostringstream os;
      os.precision(3);
      os << source << ": the armscye ring's centre is at (" << c.x() << ", " << c.y() << ", "
         << c.z() << ") m in the garment frame, " << metres(c.norm())
         << " from its origin; the scene puts the origin at the hand, so the ring is expected "
            "at x = 0 around the sleeve axis (check garment.unit and garment.axis, or move the "
            "mesh)";
      out.push_back(os.str());
    }
  }
  return out;
}

GarmentMesh loadGarmentFile(const std::string& path, const MeshLoadOptions& options,
                            const GarmentFileFrame& frame, std::vector<std::string>* warnings) {
  if (!(frame.scale > 0.0) || !std::isfinite(frame.scale))
    throw std::invalid_argument(path + ": garment scale must be a positive number");
  MeshLoadOptions file_options = options;
  file_options.weld_tolerance = options.weld_tolerance / frame.scale;
  if (options.grasp_point)
    file_options.grasp_point = toFileFrame(frame, *options.grasp_point);
  GarmentMesh mesh = loadGarmentMesh(path, file_options);
  const Eigen::Matrix3d G_R_F = garmentAxisRotation(frame.axis);
  for (auto& v : mesh.vertices)
    v = frame.scale * (G_R_F * v);
  const std::vector<std::string> found = garmentSizeWarnings(mesh, path);
  if (warnings)
    warnings->insert(warnings->end(), found.begin(), found.end());
  else
    for (const auto& w : found)
      std::fprintf(stderr, "warning: %s\n", w.c_str());
  return mesh;
}

}  // namespace armscye
