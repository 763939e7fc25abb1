// The TP-GMM baseline policy of the paper (controllers/README.md §6) behind the DressingPolicy
// interface. Data dimensions [tau, x, y, z]: tau = (t - t_start) / duration is the phase
// (0 at the start, 1 at the end of a demonstration), x, y, z the gripper position [m].
// Task frames at shoulder, elbow and hand of the (estimated) posture, A = diag(1, R), b = (0, p):
//   shoulder  origin p_s, x along p_s -> p_e
//   elbow     origin p_e, x along p_e -> p_h
//   hand      origin p_h, x along p_h -> p_e (into the sleeve)
// and z along the arm-plane normal (oriented by v_hint, towards the body), y = z x x.
// The elbow frame uses the estimated elbow directly, so estimation error enters the target, and
// nothing makes the motion end at the shoulder: it ends where the fused Gaussians put tau = 1.
// Orientation: the gripper's orientation at reset() is held.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controllers/dressing_policy.hpp"
#include "controllers/tpgmm.hpp"

namespace armscye {

inline constexpr int kDressingTaskFrames = 3;
/// Frame names in model order.
inline const std::array<std::string, kDressingTaskFrames> kDressingTaskFrameNames = {
    "shoulder", "elbow", "hand"};

/// Rotations (columns x, y, z) and origins of the three dressing task frames. Allocation free.
void dressingTaskFrameAxes(const ArmPosture& posture, const Eigen::Vector3d& v_hint,
                           std::array<Eigen::Matrix3d, kDressingTaskFrames>& R,
                           std::array<Eigen::Vector3d, kDressingTaskFrames>& p);

/// The three frames as 4-D TaskFrames over [tau, x, y, z].
std::vector<TaskFrame> dressingTaskFrames(const ArmPosture& posture, const Eigen::Vector3d& v_hint);

struct TpGmmPolicyParams {
  double duration = 5.0;                              ///< time for tau to go from 0 to 1 [s]
  Eigen::Vector3d v_hint = Eigen::Vector3d::UnitZ();  ///< towards the body: orients the frames
};

/// The learned model: a 4-D TP-GMM over [tau, x, y, z] with the three dressing frames.
struct TpGmmPolicyModel {
  TpGmmPolicyParams params;
  TpGmm model;
};

/// Throws std::invalid_argument unless the TP-GMM is valid, 4-D with 3 frames, duration > 0.
void validateTpGmmPolicyModel(const TpGmmPolicyModel& model);

class TpGmmPolicy final : public DressingPolicy {
 public:
  explicit TpGmmPolicy(TpGmmPolicyModel model);
  void reset(const PolicyInput& start) override;
  PolicyOutput step(const PolicyInput& in) override;
  std::string name() const override { return "tpgmm"; }
  std::unique_ptr<DressingPolicy> clone() const override {
    return std::make_unique<TpGmmPolicy>(*this);
  }
  const TpGmmPolicyModel& model() const { return model_; }

  /// Target position at phase tau for a posture (the tick's computation, no state change).
  Eigen::Vector3d positionAt(const ArmPosture& posture, double tau) const;

 private:
  TpGmmPolicyModel model_;
  std::vector<double> log_w_;               ///< K
  std::vector<Eigen::Vector4d> mu_;         ///< [k * P + j] frame-local means
  std::vector<Eigen::Matrix4d> lambda_;     ///< [k * P + j] frame-local precisions
  mutable std::vector<double> h_;           ///< scratch, K
  mutable std::vector<Eigen::Vector3d> m_;  ///< scratch, K
  bool started_ = false;
  double t0_ = 0.0;
  Eigen::Quaterniond q0_ = Eigen::Quaterniond::Identity();
};

/// A demonstration as TP-GMM data: rows [tau, x, y, z] and its three frames.
TpDemonstration toTpDemonstration(const Demonstration& demo, const Eigen::Vector3d& v_hint);

struct TpGmmTrainingConfig {
  Eigen::Vector3d v_hint = Eigen::Vector3d::UnitZ();  ///< towards the body
  /// k ignored (chosen by BIC in [k_min, k_max]); reg_covar 1e-5 m^2 (3 mm): smooth kinesthetic
  /// paths are nearly noise free, and thin per-frame Gaussians fuse badly.
  GmmFitConfig fit = [] {
    GmmFitConfig c;
    c.reg_covar = 1e-5;
    return c;
  }();
  int k_min = 1;
  int k_max = 10;
  /// While BIC still falls at k_max, K goes on up to this (selectByBic); <= k_max: no widening.
  int k_limit = 0;
};

struct TpGmmTrainingResult {
  TpGmmPolicyModel model;  ///< duration = mean demonstration duration
  TpGmmBicSelection selection;
  std::vector<ReconstructionError> errors;
};

/// Fits the TP-GMM with BIC; the reconstruction error reproduces each demonstration with its
/// own frames at its own phases.
TpGmmTrainingResult trainTpGmmPolicy(const std::vector<Demonstration>& demos,
                                     const TpGmmTrainingConfig& config);

ReconstructionError reconstructionError(const TpGmmPolicyModel& model, const Demonstration& demo);

}  // namespace armscye
