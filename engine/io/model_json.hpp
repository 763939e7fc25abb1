// Model and policy files (JSON), readable from any language.
//
// GMM file:
//   {"format_version": 1, "type": "gmm", "columns": [D names], "weights": [K],
//    "means": [K][D], "covariances": [K][D][D]}            (full, symmetric positive definite)
// Dressing-coordinate policy:
//   {"format_version": 1, "type": "dressing-coordinate-policy",
//    "parameters": {"progress_rate", "s_target", "l_min", "l_max", "converged_tolerance",
//                   "v_hint": [3], "arc_radius", "max_arc_fraction", "straight_min_sin"},
//    "gmms": {"delta_l": GMM, "delta_theta": GMM, "dz": GMM (optional)}}
//   each GMM object as above without format_version/type; columns [s, psi, delta_l] etc.
// TP-GMM policy:
//   {"format_version": 1, "type": "tpgmm-policy", "parameters": {"duration", "v_hint": [3]},
//    "frames": [{"frame": "shoulder", GMM}, {"frame": "elbow", ...}, {"frame": "hand", ...}]}
//   columns [tau, x, y, z]; all frames share the weights.
// Reading a file of another version or type, a wrong shape, a missing key or a covariance that
// is not positive definite throws InputError naming the file and the key.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "controllers/dressing_policy.hpp"
#include "controllers/gmm.hpp"
#include "controllers/tpgmm_policy.hpp"

namespace armscye {

inline constexpr int kModelFormatVersion = 1;

/// A GMM with the names of its dimensions.
struct NamedGmm {
  std::vector<std::string> columns;
  Gmm gmm;
};

void writeGmmJson(const std::string& path, const NamedGmm& model);
NamedGmm readGmmJson(const std::string& path);

using PolicyModel = std::variant<DressingCoordinateModel, TpGmmPolicyModel>;

void writePolicyJson(const std::string& path, const PolicyModel& model);
PolicyModel readPolicyJson(const std::string& path);

/// Reads a policy file of either type and builds the policy behind the common interface.
std::unique_ptr<DressingPolicy> loadPolicy(const std::string& path);

/// Column names the policy files use.
const std::vector<std::string>& dressingGmmColumns(const std::string& output);
const std::vector<std::string>& tpGmmColumns();

}  // namespace armscye
