// A scripted dressing path in the dressing coordinate: the progress follows (20) as in the
// learned policy, and the offsets delta_l(s), delta_theta(s) from the gripper's start are
// piecewise linear between knots (held constant outside them). The path is re-anchored on the
// *estimated* posture every tick, exactly like the learned policy, so a knot path is a policy
// in the same family with its GMR replaced by a table. Used to search for demonstrations in the
// twin and to force the inner or the outer elbow strategy in the elbow-angle experiment.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/dressing_coordinate.hpp"
#include "controllers/dressing_policy.hpp"

namespace armscye {

struct KnotPath {
  std::vector<double> s;            ///< knot progress values, strictly increasing [-]
  std::vector<double> delta_l;      ///< offset of l from its start at each knot [m]
  std::vector<double> delta_theta;  ///< offset of theta from its start at each knot [rad]
};

/// Throws std::invalid_argument on mismatched sizes, no knots, non-increasing or non-finite s.
void validateKnotPath(const KnotPath& path);

/// Piecewise-linear interpolation of (delta_l, delta_theta) at s; constant beyond the ends.
Eigen::Vector2d knotOffsets(const KnotPath& path, double s);

class KnotPathPolicy final : public DressingPolicy {
 public:
  /// `params` supplies the progress rate, goal, l bounds, v_hint and curve shape.
  KnotPathPolicy(KnotPath path, DressingCoordinateParams params);
  void reset(const PolicyInput& start) override;
  PolicyOutput step(const PolicyInput& in) override;
  std::string name() const override { return "knot-path"; }
  std::unique_ptr<DressingPolicy> clone() const override {
    return std::make_unique<KnotPathPolicy>(*this);
  }
  const KnotPath& path() const { return path_; }
  const DressingCoordinateParams& params() const { return params_; }
  DressingCoordinate start() const { return start_; }

 private:
  KnotPath path_;
  DressingCoordinateParams params_;
  bool started_ = false;
  double s_ = 0.0;
  DressingCoordinate start_;
  Eigen::Quaterniond q0_ = Eigen::Quaterniond::Identity();
};

}  // namespace armscye
