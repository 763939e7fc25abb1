#include "engine/sim/material_response.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "engine/batch/process_pool.hpp"

namespace armscye {

namespace {

Eigen::Vector3d meanOf(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& idx) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) {
    c += x[static_cast<std::size_t>(i)];
  }
  return c / static_cast<double>(idx.size());
}

// The cuff: of the loops that are not the armscye, the one farthest along the tube (+x).
const std::vector<int>& cuffLoop(const GarmentMesh& mesh) {
  const std::vector<int>* best = nullptr;
  double best_x = -1e300;
  for (std::size_t i = 0; i < mesh.boundary_loops.size(); ++i) {
    if (static_cast<int>(i) == mesh.held_loop || mesh.boundary_loops[i].empty()) {
      continue;
    }
    const double x = meanOf(mesh.vertices, mesh.boundary_loops[i]).x();
    if (x > best_x) {
      best_x = x;
      best = &mesh.boundary_loops[i];
    }
  }
  if (best == nullptr) {
    throw std::invalid_argument("measureMaterialResponse: garment '" + mesh.name +
                                "' has no boundary loop besides the armscye (no cuff)");
  }
  return *best;
}

void check(const ClothWorld& world, const char* what) {
  if (world.failed()) {
    throw std::runtime_error(std::string("measureMaterialResponse: ") + what + ": " +
                             world.failureReason());
  }
}

// The searched parameters: Bullet's two stiffness fractions. Friction is a physical Coulomb
// coefficient of the material, measured, not fitted.
std::array<double, 2> params(const GarmentMaterial& m) {
  return {m.stretch, m.bend};
}

GarmentMaterial withParams(GarmentMaterial m, const std::array<double, 2>& p) {
  m.stretch = p[0];
  m.bend = p[1];
  return m;
}

std::string encode(const MaterialResponse& r) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", r.hang_elongation, r.droop_m,
                r.drag_per_weight);
  return buf;
}

std::optional<MaterialResponse> decode(const std::optional<std::string>& s) {
  if (!s) {
    return std::nullopt;
  }
  std::istringstream in(*s);
  MaterialResponse r;
  if (!(in >> r.hang_elongation >> r.droop_m >> r.drag_per_weight)) {
    return std::nullopt;
  }
  return r;
}

}  // namespace

MaterialResponse measureMaterialResponse(const GarmentMesh& mesh, const GarmentMaterial& material,
                                         const ClothWorldConfig& cloth,
                                         const MaterialResponseConfig& config) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(config.hold_s) || !positive(config.drape_s) || !positive(config.drag_s) ||
      !positive(config.drag_speed) || !positive(config.upper_arm_m) ||
      !positive(config.forearm_m)) {
    throw std::invalid_argument("MaterialResponseConfig: every time, speed and length must be > 0");
  }
  const std::vector<int>& ring = mesh.heldEdge();
  const std::vector<int>& cuff = cuffLoop(mesh);
  const auto steps = [&](double seconds) {
    return std::max(1, static_cast<int>(std::lround(seconds / cloth.dt)));
  };

  // Held all round the ring by a still gripper at the garment origin for hold_s: node positions.
  const auto hold = [&](const Eigen::Isometry3d& W_T_garment, const char* what) {
    ClothWorld world(mesh, material, W_T_garment, cloth);
    world.setGripperPose(Eigen::Isometry3d::Identity());
    world.grasp(1e3);
    for (int i = 0, n = steps(config.hold_s); i < n; ++i) {
      world.step();
    }
    check(world, what);
    return world.nodePositions();
  };

  MaterialResponse out;
  {  // hanging: garment +x -> world -z
    Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
    W_T_garment.linear() =
        Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const std::vector<Eigen::Vector3d> x = hold(W_T_garment, "hanging sleeve");
    const double rest = (meanOf(mesh.vertices, ring) - meanOf(mesh.vertices, cuff)).norm();
    out.hang_elongation = (meanOf(x, ring) - meanOf(x, cuff)).z() / rest - 1.0;
  }
  {  // cantilever: the garment frame is the world frame
    const std::vector<Eigen::Vector3d> x = hold(Eigen::Isometry3d::Identity(), "cantilever");
    out.droop_m = meanOf(mesh.vertices, cuff).z() - meanOf(x, cuff).z();
  }
  {  // drag along a straight horizontal arm, ring 3 cm from the shoulder
    Eigen::Isometry3d W_T_garment = Eigen::Isometry3d::Identity();
    W_T_garment.translation() = Eigen::Vector3d(0.03, 0.0, 0.0);
    ClothWorld world(mesh, material, W_T_garment, cloth);
    ArmPosture arm;
    arm.p_s = Eigen::Vector3d::Zero();
    arm.p_e = Eigen::Vector3d(config.upper_arm_m, 0.0, 0.0);
    arm.p_h = Eigen::Vector3d(config.upper_arm_m + config.forearm_m, 0.0, 0.0);
    world.setArmPosture(arm);
    for (int i = 0, n = steps(config.drape_s); i < n; ++i) {
      world.step();
    }
    Eigen::Isometry3d W_T_grip = Eigen::Isometry3d::Identity();
    W_T_grip.translation() = meanOf(world.nodePositions(), ring);
    world.setGripperPose(W_T_grip);
    world.grasp(1e3);
    const int n = steps(config.drag_s);
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      W_T_grip.translation().x() += config.drag_speed * cloth.dt;
      world.setGripperPose(W_T_grip);
      const ClothStepReport r = world.step();
      if (i >= n / 2) {
        sum += r.W_f_pull.norm();
        ++count;
      }
    }
    check(world, "drag along the arm");
    out.drag_per_weight = sum / count / (world.totalMass() * std::abs(cloth.gravity.z()));
  }
  return out;
}

double responseMismatch(const MaterialResponse& r, const MaterialResponse& target) {
  const auto rel = [](double a, double t) { return (a - t) / std::max(std::abs(t), 1e-9); };
  const double e1 = rel(r.hang_elongation, target.hang_elongation);
  const double e2 = rel(r.droop_m, target.droop_m);
  const double e3 = rel(r.drag_per_weight, target.drag_per_weight);
  return std::sqrt((e1 * e1 + e2 * e2 + e3 * e3) / 3.0);
}

CalibrationResult calibrateMaterial(const GarmentMesh& mesh, const GarmentMaterial& start,
                                    const ClothWorldConfig& cloth, const MaterialResponse& target,
                                    const CalibrationConfig& config,
                                    const MaterialResponseConfig& response) {
  if (!(config.initial_step > 0.0) || !(config.min_step > 0.0) || config.max_rounds < 0 ||
      !(config.tolerance >= 0.0)) {
    throw std::invalid_argument(
        "CalibrationConfig: initial_step, min_step > 0, max_rounds, tolerance >= 0 expected");
  }
  constexpr std::array<double, 2> kLo = {0.05, 0.0};
  constexpr std::array<double, 2> kHi = {1.0, 1.0};
  CalibrationResult best;
  std::array<double, 2> p = params(start);
  for (std::size_t d = 0; d < p.size(); ++d) {
    p[static_cast<std::size_t>(d)] =
        std::clamp(p[static_cast<std::size_t>(d)], kLo[static_cast<std::size_t>(d)],
                   kHi[static_cast<std::size_t>(d)]);
  }
  best.material = withParams(start, p);
  best.response = measureMaterialResponse(mesh, best.material, cloth, response);
  best.mismatch = responseMismatch(best.response, target);
  best.start_response = best.response;
  best.start_mismatch = best.mismatch;
  best.measurements = 1;
  ProcessPoolConfig pool;
  pool.workers = config.workers;
  double step = config.initial_step;
  for (int round = 0;
       round < config.max_rounds && step >= config.min_step && best.mismatch > config.tolerance;
       ++round) {
    std::vector<std::array<double, 2>> candidates;
    for (std::size_t d = 0; d < p.size(); ++d) {
      for (double sign : {-1.0, 1.0}) {
        std::array<double, 2> c = params(best.material);
        c[d] = std::clamp(c[d] + sign * step, kLo[d], kHi[d]);
        if (c != params(best.material) &&
            std::find(candidates.begin(), candidates.end(), c) == candidates.end()) {
          candidates.push_back(c);
        }
      }
    }
    const auto results = runInChildren(
        static_cast<int>(candidates.size()),
        [&](int i) {
          return encode(measureMaterialResponse(
              mesh, withParams(best.material, candidates[static_cast<std::size_t>(i)]), cloth,
              response));
        },
        pool);
    best.measurements += static_cast<int>(candidates.size());
    bool improved = false;
    CalibrationResult next = best;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const std::optional<MaterialResponse> r = decode(results[i]);
      if (!r) {
        continue;
      }
      const double m = responseMismatch(*r, target);
      if (m < next.mismatch) {
        next.material = withParams(best.material, candidates[i]);
        next.response = *r;
        next.mismatch = m;
        improved = true;
      }
    }
    if (improved) {
      best = next;
    } else {
      step *= 0.5;
    }
  }
  return best;
}

}  // namespace armscye
