// Vision-free posture estimation from the hand position alone (controllers/README.md §4).
//
// Each tick the hand displacement dp is mapped to the joint step that moves the hand by dp with
// the smallest Q-weighted norm, eq. (9):  min dq^T Q dq  s.t.  J(q) dq = dp.  Its closed form
// (26), dq = J+ dp - (mu^T Q J+ dp / mu^T Q mu) mu with J mu = 0, equals the weighted pseudo-
// inverse Q^-1/2 (J Q^-1/2)+ dp, which is what the tick evaluates (one fixed-size SVD).
// Near the straight arm J loses rank (the hand cannot move away from the shoulder): there the
// smallest singular value of J Q^-1/2 falls below `singular_threshold` and a damped inverse
// (damping growing smoothly to `max_damping` at rank loss) keeps the step finite and drops the
// unreachable radial part instead of producing huge joint steps. Away from it the step is (26)
// exactly. The recursion (10) accumulates q; positions follow from forward kinematics, so the
// segment lengths of the initial posture are kept exactly.
//
// The paper assumes a fixed shoulder. A person who leans or is pulled forward moves it, and the
// hand displacement is then explained by joint motion that did not happen. The bounded variant
// (Q_shoulder finite) makes the shoulder's displacement o three more unknowns of the same
// weighted minimum norm, with a prior that ties o to the initial shoulder:
//   min dq^T Q dq + dy^T Qs dy + kappa (o + dy)^T Qs (o + dy)  s.t.  J dq + dy = dp,
// whose solution is mu = (J Q^-1 J^T + Ws^-1)^-1 (dp + kappa / (1 + kappa) o), dq = Q^-1 J^T mu,
// dy = Ws^-1 mu - kappa / (1 + kappa) o with Ws = (1 + kappa) Qs; kappa / (1 + kappa) =
// 1 - exp(-tick / shoulder_return_s), so the prior's pull does not depend on the tick rate. The 3 x
// 3 system is always full rank (Ws^-1 > 0), so the straight arm needs no damping there; the prior
// keeps the offset bounded (a still shoulder is pulled back to where it started).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <vector>

#include "controllers/arm_model.hpp"

namespace armscye {

struct EstimatorConfig {
  /// Diagonal of Q: larger = that joint moves less. Default: the paper's fit (19).
  Eigen::Vector4d Q_diag{207.89, 654.28, 99.89, 184.65};
  /// true: dp = p_h(T) - f(q_hat(T-1)), so the estimate's hand stays on the measured hand and
  /// linearisation error does not accumulate. false: the paper's recursion (10) with
  /// dp = p_h(T) - p_h(T-1).
  bool feedback = true;
  /// Smallest singular value of J Q^-1/2 below which damping starts [m/rad, weighted].
  double singular_threshold = 2e-3;
  /// Damping reached at rank loss [same units as the singular values].
  double max_damping = 2e-3;
  /// Largest joint step per tick [rad]; a measurement spike cannot fling the estimate.
  double max_step = 0.05;
  /// The elbow does not hyperextend: flexion phi is kept >= 0 (the initial posture has phi >= 0
  /// by the chart's construction). Without it an unreachable hand folds the estimate through
  /// the straight arm onto the mirrored posture.
  bool no_hyperextension = true;
  /// The shoulder's step weight per axis [1/m^2], in Q's units: fitted like Q from a movement's
  /// shoulder track (fitShoulderQ). Infinite (the default): the paper's fixed shoulder.
  Eigen::Vector3d Q_shoulder = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  /// The prior's time constant: with the hand still, an offset the joints can explain returns to
  /// the initial shoulder over this time [s] (kappa per tick from it and tick_s); infinite: no
  /// prior, the offset may wander.
  double shoulder_return_s = 5.0;
  /// The estimator's tick [s] (the control rate it runs at), for the prior's time constant.
  double tick_s = 0.001;
  /// Largest shoulder step per tick [m] (a measurement spike cannot fling it).
  double max_shoulder_step = 0.002;
};

/// Mutable estimator state; q_hat(0) = q_0 from the known initial posture.
struct EstimatorState {
  ArmAngles q = ArmAngles::Zero();                     ///< q_hat [rad]
  Eigen::Vector3d p_h_prev = Eigen::Vector3d::Zero();  ///< last measured hand [m]
  ArmPosture posture;                                  ///< f(q_hat) [m]
  double min_singular_value = 0.0;  ///< of J Q^-1/2 at the last step (rank diagnostic)
  /// The estimated shoulder's displacement from the initial posture's (the bounded variant;
  /// zero for the paper's estimator) [m]; `posture` includes it.
  Eigen::Vector3d o_shoulder = Eigen::Vector3d::Zero();
  long steps = 0;
};

/// Starts the recursion at the known initial posture (its angles in the model's chart).
EstimatorState initEstimator(const ArmModel& model, const ArmPosture& initial);

/// One tick: update the estimate from the measured hand position p_h [m]. Allocation free.
void estimateStep(const ArmModel& model, const EstimatorConfig& config, EstimatorState& state,
                  const Eigen::Vector3d& p_h);

/// The closed form (26) for a full-rank J, kept for reference and tests.
ArmAngles minNormStepClosedForm(const HandJacobian& J, const Eigen::Vector4d& Q_diag,
                                const Eigen::Vector3d& dp);

/// The weighted step the tick uses (equal to (26) when J Q^-1/2 is well conditioned).
/// `min_singular_value` (optional) reports the smallest singular value of J Q^-1/2.
ArmAngles minNormStep(const HandJacobian& J, const EstimatorConfig& config,
                      const Eigen::Vector3d& dp, double* min_singular_value = nullptr);

/// Q from a movement (17)-(19): diag(1 / sum_i dq_i^2) per joint, over consecutive angle steps.
/// A joint that never moves gets the largest finite entry of the others times `still_factor`
/// (it is the stiffest), so Q stays finite and positive. Needs at least two samples.
Eigen::Vector4d fitQ(const std::vector<ArmAngles>& angles, double still_factor = 10.0);

/// Q_shoulder from the same movement's shoulder positions, as fitQ does for the joints:
/// 1 / sum of squared steps per axis; an axis that never moves gets the largest of the others
/// times `still_factor`, and a shoulder that never moves at all infinity (the fixed shoulder).
Eigen::Vector3d fitShoulderQ(const std::vector<Eigen::Vector3d>& W_p_shoulder,
                             double still_factor = 10.0);

/// Angles of a posture sequence in the chart of `model` (for fitQ from positions).
std::vector<ArmAngles> anglesOf(const ArmModel& model, const std::vector<ArmPosture>& postures);

/// Calibration between the two robot bases, eq. (3): x^D = D_T_I x^I.
struct Calibration {
  Eigen::Isometry3d D_T_I = Eigen::Isometry3d::Identity();
};

/// Hand position in the dressing robot's base frame from the interactive robot's end effector
/// pose (column-major 4x4 as libfranka's O_T_EE), eq. (4).
Eigen::Vector3d handInDressingFrame(const Calibration& calibration,
                                    const std::array<double, 16>& I_T_EE);

}  // namespace armscye
