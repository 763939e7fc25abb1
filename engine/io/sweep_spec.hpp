// Ablation sweep specifications (YAML): a base scenario, axes of values, repeats with seeds, and
// their expansion into jobs with stable IDs. The sweep never knows the scenario's schema: an
// axis names a dotted key path and the job's scenario is the base with those keys set.
//
//   name: stretch_elbow              # optional, default: the spec file's stem
//   description: ...                 # optional free text
//   base: ../scenarios/default.yaml  # relative to the spec's folder unless absolute
//   repeats: 3                       # seeds per parameter set (default 1)
//   seed: 1                          # first seed; repeat r gets seed + r (default: the base
//                                    # scenario's own seed, else 1); also seeds `random` axes
//   seed_key: seed                   # scenario key that receives the seed (default "seed")
//   episode_timeout_s: 600           # wall-time limit of one episode (default 600)
//   render: none                     # --render of the episode (default none)
//   fixed: {human.mode: compliant}   # keys set in every job
//   axes:                            # crossed with each other, in this order
//     - key: interactive.stretch
//       values: [true, false]
//     - key: posture.elbow_angle_deg
//       range: {start: 0, stop: 90, step: 30}   # stop included when on the grid
//     - key: interactive.k_x
//       random: {min: 100, max: 1000, count: 4, log: false, integer: false}  # seeded samples
//     - zip:                         # advance together (equal lengths), crossed with the rest
//         - {key: noise.calibration_translation_m, values: [0.0, 0.01]}
//         - {key: noise.calibration_rotation_deg, values: [0.0, 2.0]}
//
// Values are YAML scalars, kept as their text (numbers from ranges and samples in shortest
// round-trip form), so the same spec always yields the same jobs, IDs and scenarios.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace armscye {

/// One swept key and its values, in spec order.
struct SweepAxis {
  std::string key;                  ///< dotted key path in the scenario
  std::vector<std::string> values;  ///< scalar texts
  int zip_group = -1;               ///< index of its zip group, -1 when crossed on its own
};

struct SweepSpec {
  std::filesystem::path spec_path;      ///< the YAML file (absolute)
  std::string name;                     ///< default: spec file stem
  std::filesystem::path base_scenario;  ///< absolute
  int repeats = 1;
  /// Seed of repeat 0; repeat r gets seed + r. The spec's `seed` when it gives one, else the
  /// base scenario's own value at seed_key (loadSweepSpec reads it), else 1. A spec that gives
  /// no seed never replaces the base's. `random` axes draw with the spec's seed (1 when absent).
  std::int64_t seed = 1;
  std::string seed_source = "default";    ///< where `seed` came from: "spec", "base", "default"
  std::optional<std::int64_t> base_seed;  ///< the base scenario's own seed, when it has one
  std::string seed_key = "seed";          ///< scenario key receiving the seed
  double episode_timeout_s = 600.0;
  std::string render = "none";
  std::vector<std::pair<std::string, std::string>> fixed;  ///< key, scalar text
  std::vector<SweepAxis> axes;
};

/// One episode to run: the axis values (axis order), its seed and its stable ID.
struct SweepJob {
  std::string id;  ///< 16 hex digits: hash (FNV-1a 64 + fmix64) of the sorted "key=value" lines
  std::size_t index = 0;  ///< position in the expansion (shards are taken round-robin on it)
  std::vector<std::pair<std::string, std::string>> params;  ///< axis key, value
  std::int64_t seed = 0;
  int repeat = 0;
};

/// Parses a spec; throws InputError naming the file, the line and the key on bad input. The base
/// scenario must exist and be a YAML map; without a `seed` in the spec the jobs' seeds start
/// from the base's own (applyBaseSeed).
SweepSpec loadSweepSpec(const std::filesystem::path& path);

/// Records the base scenario's seed (its value at seed_key) and, when the spec gives none, makes
/// it the jobs' first seed. Throws InputError naming the base file when that value is not an
/// integer.
void applyBaseSeed(SweepSpec& spec, const YAML::Node& base);

/// The scalar text at a dotted key of a YAML map; nullopt when absent or not a scalar.
std::optional<std::string> dottedScalar(const YAML::Node& root, const std::string& dotted_key);

/// Parses spec text as if read from `path` (tests).
SweepSpec parseSweepSpec(const std::string& yaml_text, const std::filesystem::path& path);

/// All jobs: axes (and zip groups) crossed in spec order, the last varying fastest, then repeats.
/// Throws InputError when two jobs would have the same parameters.
std::vector<SweepJob> expandJobs(const SweepSpec& spec);

/// The ID of a parameter set (order-independent).
std::string jobId(const std::vector<std::pair<std::string, std::string>>& params);

/// Sets a dotted key in a YAML map, creating intermediate maps; `value_text` becomes a scalar.
/// Throws InputError when a key on the path holds a non-map value.
void setDottedKey(YAML::Node& root, const std::string& dotted_key, const std::string& value_text);

/// The job's scenario: the base with fixed keys, axis values and seed set; relative values of keys
/// ending in "file" are made absolute against the base scenario's folder.
YAML::Node jobScenario(const SweepSpec& spec, const YAML::Node& base, const SweepJob& job);

/// Loads the base scenario (InputError when missing, unparsable or not a map).
YAML::Node loadBaseScenario(const SweepSpec& spec);

/// Which slice of the jobs a process runs: jobs with index % count == index.
struct Shard {
  int index = 0;
  int count = 1;
};

/// Parses "I/N" (0 <= I < N); throws InputError otherwise.
Shard parseShard(const std::string& text);

/// The jobs of one shard, in expansion order.
std::vector<SweepJob> shardJobs(const std::vector<SweepJob>& jobs, const Shard& shard);

}  // namespace armscye
