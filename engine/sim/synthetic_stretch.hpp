// A synthetic stretch for the posture-estimation demo and tests, independent of the estimator:
// the hand is pulled along shoulder->hand with a slowly rising force and the arm follows
// quasi-statically by joint stiffness against its own partly supported weight,
// K (q - q_rest) = J^T F + (1 - support) tau_g(q), solved by Newton's method, with a small seeded
// tremor on the force. Without gravity this would be a Q = K weighted minimum-norm response, the
// estimator's own rule; the posture-dependent weight makes it a different one, so the error is a
// real measurement of the estimator's modelling assumption.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "controllers/arm_model.hpp"

namespace armscye {

struct SyntheticStretchConfig {
  Eigen::Vector4d joint_stiffness{20.0, 40.0, 6.0, 15.0};  ///< per joint [Nm/rad]
  double force_max = 25.0;                                 ///< final pull along shoulder->hand [N]
  double duration = 4.0;                                   ///< [s]
  double rate = 100.0;                                     ///< samples per second [Hz]
  double tremor = 0.5;                           ///< std of a random-walk force tremor [N]
  Eigen::Vector3d segment_mass{2.0, 1.2, 0.45};  ///< upper arm, forearm, hand [kg] (75 kg person)
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};      ///< in the posture's frame [m/s^2]
  double support = 0.6;  ///< fraction of the arm's weight the person holds up [-]
  std::uint64_t seed = 1;
};

struct SyntheticStretch {
  std::vector<double> t;             ///< [s]
  std::vector<ArmPosture> postures;  ///< ground truth [m]
  std::vector<ArmAngles> angles;     ///< ground truth [rad]
};

/// Stretches the arm starting from (and at rest in) `start`.
SyntheticStretch synthesizeStretch(const ArmPosture& start, const SyntheticStretchConfig& config);

}  // namespace armscye
