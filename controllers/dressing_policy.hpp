// Dressing policies of robot D (controllers/README.md §6) behind one interface, so an experiment
// swaps the dressing-coordinate policy for the TP-GMM baseline and nothing else changes.
//
// Dressing-coordinate policy. Three GMMs on the inputs (s, psi): delta_l, delta_theta and
// (optionally) dz, the gripper's rotation about its own z axis, all relative to the start of the
// motion. Each tick: the progress follows (20), s <- s + min(c, s_target - s) with c =
// progress_rate dt; the curve of the *estimated* posture gives psi; GMR gives the deltas; the
// target is fromDressingCoordinate(curve, {s, clamp(l0 + delta_l, l_min, l_max), theta0 +
// delta_theta}) and q0 Rz(dz), where s0, l0, theta0, q0 are the gripper's values at reset().
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/arm_model.hpp"
#include "controllers/dressing_coordinate.hpp"
#include "controllers/gmm.hpp"
#include "controllers/gmr.hpp"

namespace armscye {

/// What a dressing policy sees each tick.
struct PolicyInput {
  ArmPosture posture_estimate;                                    ///< estimated arm [m]
  double t = 0.0;                                                 ///< time [s]
  double dt = 1e-3;                                               ///< control period [s]
  Eigen::Vector3d x_gripper = Eigen::Vector3d::Zero();            ///< dressing gripper [m]
  Eigen::Quaterniond q_gripper = Eigen::Quaterniond::Identity();  ///< its orientation
};

/// The dressing gripper's Cartesian target.
struct PolicyOutput {
  Eigen::Vector3d x_target = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Quaterniond q_target = Eigen::Quaterniond::Identity();
  double s = 0.0;          ///< progress (dressing coordinate) or phase (TP-GMM) [-]
  bool converged = false;  ///< the policy considers the motion finished
};

/// A dressing policy: reset() at the start of a motion, then step() once per control tick.
/// step() allocates nothing and does not throw; step() before reset() resets on that input.
class DressingPolicy {
 public:
  virtual ~DressingPolicy() = default;
  virtual void reset(const PolicyInput& start) = 0;
  virtual PolicyOutput step(const PolicyInput& in) = 0;
  virtual std::string name() const = 0;
  /// An independent copy in the same state (for look-ahead rollouts; allocates, not in the tick).
  virtual std::unique_ptr<DressingPolicy> clone() const = 0;
};

/// One kinesthetic demonstration: gripper poses over time and the static arm posture.
struct Demonstration {
  std::string name;  ///< e.g. the file it came from
  ArmPosture posture;
  std::vector<double> t;              ///< [s], strictly increasing
  std::vector<Eigen::Vector3d> x;     ///< gripper position [m]
  std::vector<Eigen::Quaterniond> q;  ///< gripper orientation (unit)
};

struct DressingCoordinateParams {
  double progress_rate = 0.2;         ///< c / dt in (20) [1/s]: hand to shoulder in about 5 s
  double s_target = 1.0;              ///< progress goal (the shoulder) [-]
  double l_min = 0.0;                 ///< lower bound on l [m]
  double l_max = 0.25;                ///< upper bound on l: keeps the gripper near the arm [m]
  double converged_tolerance = 1e-3;  ///< |s_target - s| below this is converged [-]
  Eigen::Vector3d v_hint =
      Eigen::Vector3d::UnitZ();  ///< towards the body: orients the plane normal
  DressingCurveConfig curve;     ///< progress-curve shape
};

/// The learned model of the dressing-coordinate policy.
struct DressingCoordinateModel {
  DressingCoordinateParams params;
  Gmm delta_l;            ///< columns s, psi, delta_l [-, rad, m]
  Gmm delta_theta;        ///< columns s, psi, delta_theta [-, rad, rad]
  std::optional<Gmm> dz;  ///< columns s, psi, dz [-, rad, rad]; none: orientation held
};

/// Throws std::invalid_argument on invalid GMMs (3-D), bounds or rates.
void validateDressingCoordinateModel(const DressingCoordinateModel& model);

class DressingCoordinatePolicy final : public DressingPolicy {
 public:
  explicit DressingCoordinatePolicy(DressingCoordinateModel model);
  void reset(const PolicyInput& start) override;
  PolicyOutput step(const PolicyInput& in) override;
  std::string name() const override { return "dressing-coordinate"; }
  std::unique_ptr<DressingPolicy> clone() const override {
    return std::make_unique<DressingCoordinatePolicy>(*this);
  }
  const DressingCoordinateModel& model() const { return model_; }
  /// Start values captured by reset(): s0, l0, theta0.
  DressingCoordinate start() const { return start_; }

 private:
  DressingCoordinateModel model_;
  GmrModel<2, 1> gmr_l_, gmr_theta_, gmr_z_;
  GmrWorkspace<2, 1> ws_l_, ws_theta_, ws_z_;
  bool started_ = false;
  double s_ = 0.0;
  DressingCoordinate start_;
  Eigen::Quaterniond q0_ = Eigen::Quaterniond::Identity();
};

/// Rotation angle of q about the unit z axis of q0 (the twist of q0^-1 q about z) [rad].
double twistAboutZ(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q);

/// Samples of one demonstration in dressing coordinates: rows (s, psi, delta_l, delta_theta, dz)
/// with delta_theta and dz unwrapped along the motion.
Eigen::MatrixXd dressingCoordinateSamples(const Demonstration& demo,
                                          const DressingCoordinateParams& params);

struct DressingTrainingConfig {
  DressingCoordinateParams params;  ///< copied into the model
  GmmFitConfig fit;                 ///< k ignored: chosen by BIC in [k_min, k_max]
  int k_min = 1;
  int k_max = 10;
  /// While BIC still falls at k_max, K goes on up to this (selectByBic); <= k_max: no widening.
  int k_limit = 0;
  bool fit_dz = true;  ///< learn dz; otherwise the orientation is held
  /// Extra variance on the psi column during EM [rad^2]. Each demonstration has one elbow angle,
  /// so without it a component fitted to one demonstration is a sliver in psi and GMR cannot
  /// blend neighbouring demonstrations at an elbow angle between them. 0.01 = (5.7 deg)^2.
  double psi_variance = 0.01;
  /// The goal s_target is the largest of the demonstrations' final progress, so a policy taught
  /// over the shoulder (s > 1) ends there. The largest, not the mean: a demonstration ends as
  /// soon as its own posture is dressed (an expert, or a search that counts the path's length,
  /// stops there), so each end is the least its posture needed, and the largest is the least
  /// that dressed every demonstrated posture. false keeps params.s_target.
  bool s_target_from_demos = true;
};

/// Per-demonstration reconstruction error of a policy model [m].
struct ReconstructionError {
  std::string name;
  double rms = 0.0;
  double max = 0.0;
};

struct DressingTrainingResult {
  DressingCoordinateModel model;
  BicSelection delta_l, delta_theta, dz;  ///< dz empty when not fitted
  std::vector<ReconstructionError> errors;
};

/// Converts the demonstrations to dressing coordinates and fits the GMMs with BIC (and sets
/// s_target from their ends, DressingTrainingConfig::s_target_from_demos). The
/// reconstruction error replays each demonstration's s through GMR on its own posture.
/// Throws std::invalid_argument on no demonstrations or a demonstration with < 2 samples.
DressingTrainingResult trainDressingCoordinatePolicy(const std::vector<Demonstration>& demos,
                                                     const DressingTrainingConfig& config);

/// Reconstruction error of `model` on one demonstration (GMR at each sample's s).
ReconstructionError reconstructionError(const DressingCoordinateModel& model,
                                        const Demonstration& demo);

}  // namespace armscye
