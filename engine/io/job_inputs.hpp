// What a sweep job's result depends on, as content hashes: the job's resolved scenario (the
// text its episode reads), the contents of every file that scenario names (values of keys
// ending in "file": policy.file, garment.file, ...) and the episode program itself (the bytes of
// its executable, which hold all of the twin's code). A result is reused only when all three
// are unchanged; a job whose recorded inputs differ is stale and says which part changed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

namespace armscye {

/// 16 hex digits of a 64-bit FNV-1a hash (what job IDs and inputs use).
std::string hashText(const std::string& text);

/// Hash of a file's bytes (hashText of its content). Throws InputError naming the file when it
/// cannot be read.
std::string fileContentHash(const std::filesystem::path& path);

/// Content hashes of files, each file read once.
class FileHashCache {
 public:
  /// The file's hash, or "missing" when it does not exist or cannot be read.
  const std::string& get(const std::string& path);

 private:
  std::map<std::string, std::string> hashes_;
};

struct JobInputs {
  std::string scenario;                                    ///< hash of the scenario text
  std::vector<std::pair<std::string, std::string>> files;  ///< named file, its hash (sorted)
  std::string program;                                     ///< hash of the episode program
  std::string hash;  ///< all of the above in one: what a result is matched on

  nlohmann::json toJson() const;  ///< {"scenario", "files": {path: hash}, "program"}
};

/// The inputs of a job whose scenario is `scenario` (emitted as `scenario_text`): the files are
/// the scalar values of keys ending in "file" anywhere in it (absolute paths).
JobInputs jobInputs(const std::string& scenario_text, const YAML::Node& scenario,
                    const std::string& program_hash, FileHashCache& files);

/// What differs between recorded inputs (a result line's "inputs", possibly absent) and `now`,
/// in words ("the scenario changed; policy.file /a/p.json changed; the episode program
/// changed"); empty when nothing differs.
std::string inputsDifference(const nlohmann::json& recorded, const JobInputs& now);

}  // namespace armscye
