// Scenario files: one YAML file fully describes a dressing episode. The loader is a thin layer
// over the plain config structs: it starts from their defaults, overrides what the file gives,
// and rejects anything else with "file:line:column: key: what was expected" (std::runtime_error
// via ScenarioError). Relative paths in the file are relative to the file's folder.
//
// Every key, its type, default, range and meaning: docs/scenario-keys.md, generated (by
// `armscye-dress --keys-markdown`) from the one description of each key, the visit functions in
// engine/episode/scenario_keys.cpp, which the loader walks too.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "controllers/bimanual_controller.hpp"
#include "controllers/dressing_policy.hpp"
#include "controllers/dressing_scheme.hpp"
#include "controllers/knot_path_policy.hpp"
#include "engine/episode/safety_metrics.hpp"
#include "engine/io/errors.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace armscye {

/// A scenario file that cannot be used; what() is "file:line:column: key: problem". The I/O
/// layer's InputError, under the name the scenario code has always used.
using ScenarioError = InputError;

/// The scenario file format this program reads (`format_version`).
inline constexpr int kScenarioFormatVersion = 1;

enum class PolicyType { dressing_coordinate, tpgmm, knot_path };
enum class PostureSource { estimated, ground_truth };
enum class QWeights { paper, identity, fitted, given };

std::string policyTypeName(PolicyType type);
/// The shipped policy of a learned type (assets/policies/), used when `policy.file` is not given.
std::string defaultPolicyFile(PolicyType type);
std::string postureSourceName(PostureSource source);

struct PolicySpec {
  PolicyType type = PolicyType::dressing_coordinate;
  std::string file;  ///< policy JSON (absolute after loading); unused by knot-path
  /// Overrides of the progress dynamics; nullopt = the policy file's values.
  std::optional<double> progress_rate;   ///< [1/s]
  std::optional<double> s_target;        ///< [-]
  KnotPath knots;                        ///< knot-path only
  DressingCoordinateParams knot_params;  ///< knot-path: progress, l bounds, curve
};

/// When an episode ends and how it is judged (see the README's outcome labels). The label of a
/// dressing that ran to the end is read from the sleeve's coverage of the arm once the cloth is
/// at rest after the policy converged (judge.hpp).
struct OutcomeConfig {
  /// Success: the opening encircles the upper arm and crosses its axis at most this far below
  /// the shoulder joint (equivalently upper_arm_ratio >= 1 - this / upper-arm length): above the
  /// deltoid's insertion (about 40 % down the mannequin's 25 cm upper arm), where a sleeve hangs
  /// from the shoulder cap instead of sitting on the upper arm [m].
  double success_seam_gap_m = 0.10;
  /// stuck_at_elbow: the opening rests with its crossing at most this far from the elbow joint
  /// along either segment: the reach of the progress curve's elbow fillet (r <= 0.06 m), the
  /// bony region a sleeve catches on [m].
  double elbow_region_m = 0.06;
  /// The cloth is at rest when the ring centroid moves slower than this (2 mm/s: a ring that
  /// creeps less than 1 mm over the hold) ...
  double rest_speed_mps = 0.002;
  /// The ring's speed is its centroid's displacement over this window (WindowedSpeed: long
  /// against the cloth solver's sample-to-sample jitter) [s].
  double ring_speed_window_s = 0.25;
  double rest_hold_s = 0.5;   ///< ... continuously for this long [s]
  double min_winding = 0.5;   ///< |winding number| about an arm segment that counts as once
  double stall_time_s = 2.0;  ///< no ring progress this long while pulling: elbow_stall event [s]
  double stall_progress = 0.01;       ///< ring progress below this gain counts as none [-]
  double elbow_margin = 0.05;         ///< ring within the elbow arc +- this is "at the elbow" [-]
  double collision_depth_m = 0.005;   ///< executed gripper penetration that counts as a hit [m]
  double lookahead_s = 0.5;           ///< FCL vets this much of the policy ahead [s]
  double lookahead_interval_s = 0.1;  ///< and does so this often [s]
  double lookahead_margin_m = 0.005;  ///< clearance the planned path must keep [m]
  double slip_fraction = 0.5;       ///< grasp counts as lost when this share of nodes has gone [-]
  double sample_interval_s = 0.01;  ///< time-series resolution [s]
};

struct EpisodeLimits {
  double duration_s = 20.0;    ///< simulated time limit [s]
  double start_delay_s = 0.3;  ///< robots settle (and I stretches) before D moves [s]
  /// After the policy converged the episode waits for the cloth to rest at most this long; a
  /// label read at the cap is flagged not_at_rest [s].
  double settle_max_s = 6.0;
};

struct Scenario {
  std::string source = "<built-in>";  ///< the file it came from
  DressingSceneConfig scene;
  BimanualConfig controller;
  PolicySpec policy;
  PostureSource posture_source = PostureSource::estimated;
  QWeights q_weights = QWeights::paper;
  /// The estimator's free shoulder (beyond the paper): applied as EstimatorConfig::Q_shoulder by
  /// the scheme's set-up; false: the paper's fixed shoulder.
  bool free_shoulder = false;
  /// Its step weight [1/m^2], the same on each axis (the drift's direction is not known in
  /// advance): 2e5, the scale fitShoulderQ gives a 6 cm forward drift in the estimator's synthetic
  /// drift test, rescaled by the paper's Q over that test's fitted Q (about 0.15).
  double shoulder_weight_per_m2 = 2e5;
  double hand_position_noise = 0.0;  ///< std dev added to I's measured TCP position [m]
  /// D's force limit on its own external-force estimate (DressingSchemeConfig) [N]; 0 = none.
  double force_limit_N = 0.0;
  /// D's explicit coordination with I at the elbow (DressingSchemeConfig::gate); off by default.
  CoordinationGate gate;
  EpisodeLimits limits;
  OutcomeConfig outcome;
  SafetyThresholds safety;  ///< thresholds of the safety metrics (they only observe)
};

/// What an experiment replaces in its base scenario file before it is validated.
struct ScenarioOverrides {
  ScenarioOverrides() = default;
  ScenarioOverrides(std::optional<std::string> type, std::optional<std::string> file)
      : policy_type(std::move(type)), policy_file(std::move(file)) {}
  std::optional<std::string> policy_type;  ///< "dressing-coordinate" | "tpgmm" | "knot-path"
  std::optional<std::string> policy_file;  ///< replaces policy.file (knot-path: removed)
  std::optional<std::uint64_t> seed;       ///< replaces the top-level seed
  /// Dotted scenario keys and YAML values set last (`--set posture.elbow_angle_deg=90`),
  /// validated like the file's own keys; a relative value of a key ending in `file` is relative
  /// to the working folder. Maps on the way are created.
  std::vector<std::pair<std::string, std::string>> set;
};

/// Splits "key=value" (a --set argument); throws InputError naming `option` otherwise.
std::pair<std::string, std::string> splitKeyValue(const std::string& text,
                                                  const std::string& option);

/// Reads a scenario file, applies `overrides` to its YAML (so a base file whose policy file is
/// not there yet still loads with another one) and validates it. Throws ScenarioError
/// (InputError) with the "file:line:column: key: problem" message.
Scenario loadScenario(const std::string& path, const ScenarioOverrides& overrides = {});
/// Same from YAML text; `source` names it in messages, `base_dir` resolves relative paths.
Scenario parseScenario(const std::string& yaml, const std::string& source,
                       const std::string& base_dir);

/// The policy the scenario names (files loaded, knot paths built). Throws ScenarioError.
std::unique_ptr<DressingPolicy> makePolicy(const Scenario& scenario);

}  // namespace armscye
