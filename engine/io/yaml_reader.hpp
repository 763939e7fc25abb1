// The project's one strict YAML reader: a map is read key by key, each key checked for type
// and range against the caller's default, and finish() rejects keys nobody asked for. Every
// error is an InputError reading "FILE:LINE:COLUMN: dotted.key: what was expected" (line and
// column omitted when yaml-cpp has no position). Used by the scenario, material and sweep
// loaders.
#pragma once

#include <cmath>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "engine/io/errors.hpp"

namespace armscye {

/// "FILE:LINE:COLUMN: key: what" at `at`'s position (FILE alone when it has none).
std::string yamlErrorText(const std::string& source, const YAML::Node& at, const std::string& key,
                          const std::string& what);

/// Parses YAML text; a syntax error becomes "FILE:LINE:COLUMN: malformed YAML: ...".
YAML::Node parseYaml(const std::string& text, const std::string& source);

/// A short description of a node for messages: its scalar text, "a list", "a map" or "nothing".
std::string yamlNodeText(const YAML::Node& n);

class YamlSection {
 public:
  /// `node` may be undefined (every key then keeps its default). `path` is the dotted key of
  /// this map ("" for the file's root). Throws on a node that is not a map or on duplicate keys
  /// (yaml-cpp keeps the last of two equal keys silently).
  YamlSection(const YAML::Node& node, std::string source, std::string path);

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& what) const;
  /// At key `name` of this map (or at the map itself when the key is absent).
  [[noreturn]] void fail(const std::string& name, const std::string& what) const;

  std::string full(const std::string& name) const;
  /// Marks `name` as known; true when it is present and not null.
  bool has(const std::string& name);
  YamlSection sub(const std::string& name);

  double number(const std::string& name, double value, double lo = -HUGE_VAL, double hi = HUGE_VAL);
  int integer(const std::string& name, int value, int lo, int hi);
  bool boolean(const std::string& name, bool value);
  std::string string(const std::string& name, std::string value);
  std::string choice(const std::string& name, std::string value,
                     std::initializer_list<const char*> options);
  /// The index in `options` of the given key's text ("expected one of a, b, got 'c'" otherwise).
  std::size_t choiceIndex(const std::string& name, const std::vector<std::string>& options);
  /// A list of finite numbers of `size_or_zero` entries (0: any length).
  std::vector<double> list(const std::string& name, std::size_t size_or_zero);
  Eigen::Vector3d vec3(const std::string& name, const Eigen::Vector3d& value);
  /// A file path, relative to `base_dir` when relative; must name an existing file.
  std::string path(const std::string& name, const std::string& base_dir);

  /// Rejects keys nobody read.
  void finish() const;
  const YAML::Node& node() const { return node_; }
  const std::string& source() const { return source_; }

 private:
  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::set<std::string> seen_;
};

}  // namespace armscye
