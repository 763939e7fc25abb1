#include "engine/io/yaml_reader.hpp"

#include <filesystem>
#include <sstream>
#include <utility>

namespace armscye {

std::string yamlErrorText(const std::string& source, const YAML::Node& at, const std::string& key,
                          const std::string& what) {
  std::ostringstream os;
  os << source;
  if (at && at.Mark().line >= 0)
    os << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
  os << ": " << key << ": " << what;
  return os.str();
}

YAML::Node parseYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream os;
    os << source;
    if (e.mark.line >= 0)
      os << ":" << e.mark.line + 1 << ":" << e.mark.column + 1;
    os << ": malformed YAML: " << e.msg;
    throw InputError(os.str());
  }
}

std::string yamlNodeText(const YAML::Node& n) {
  if (n.IsScalar())
    return n.Scalar();
  return n.IsSequence() ? "a list" : n.IsMap() ? "a map" : "nothing";
}

YamlSection::YamlSection(const YAML::Node& node, std::string source, std::string path)
    : node_(node), source_(std::move(source)), path_(std::move(path)) {
  if (node_ && !node_.IsMap())
    fail(node_, path_.empty() ? "the file" : path_, "expected a map of keys");
  std::set<std::string> keys;
  if (node_)
    for (const auto& kv : node_)
      if (!keys.insert(kv.first.Scalar()).second)
        fail(kv.first, full(kv.first.Scalar()), "duplicate key");
}

void YamlSection::fail(const YAML::Node& at, const std::string& key,
                       const std::string& what) const {
  throw InputError(yamlErrorText(source_, at, key, what));
}

void YamlSection::fail(const std::string& name, const std::string& what) const {
  fail(node_[name] ? node_[name] : node_, full(name), what);
}

std::string YamlSection::full(const std::string& name) const {
  return path_.empty() ? name : path_ + "." + name;
}

bool YamlSection::has(const std::string& name) {
  seen_.insert(name);
  return node_ && node_[name] && !node_[name].IsNull();
}

YamlSection YamlSection::sub(const std::string& name) {
  seen_.insert(name);
  return YamlSection(node_ ? node_[name] : YAML::Node(), source_, full(name));
}

double YamlSection::number(const std::string& name, double value, double lo, double hi) {
  if (!has(name))
    return value;
  const YAML::Node n = node_[name];
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v))
    fail(n, full(name), "expected a number, got '" + yamlNodeText(n) + "'");
  if (!std::isfinite(v))
    fail(n, full(name), "expected a finite number, got '" + yamlNodeText(n) + "'");
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "expected a number in [" << lo << ", " << hi << "], got " << v;
    fail(n, full(name), os.str());
  }
  return v;
}

int YamlSection::integer(const std::string& name, int value, int lo, int hi) {
  const double v = number(name, value, lo, hi);
  if (v != std::floor(v))
    fail(name, "expected an integer");
  return static_cast<int>(v);
}

bool YamlSection::boolean(const std::string& name, bool value) {
  if (!has(name))
    return value;
  const YAML::Node n = node_[name];
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(n, full(name), "expected true or false, got '" + yamlNodeText(n) + "'");
  return v;
}

std::string YamlSection::string(const std::string& name, std::string value) {
  if (!has(name))
    return value;
  const YAML::Node n = node_[name];
  if (!n.IsScalar())
    fail(n, full(name), "expected a string");
  return n.Scalar();
}

std::string YamlSection::choice(const std::string& name, std::string value,
                                std::initializer_list<const char*> options) {
  if (!has(name))
    return value;
  return *(options.begin() +
           choiceIndex(name, std::vector<std::string>(options.begin(), options.end())));
}

std::size_t YamlSection::choiceIndex(const std::string& name,
                                     const std::vector<std::string>& options) {
  const std::string v = string(name, "");
  for (std::size_t i = 0; i < options.size(); ++i)
    if (v == options[i])
      return i;
  std::string list;
  for (const std::string& o : options)
    list += (list.empty() ? "" : ", ") + o;
  fail(name, "expected one of " + list + ", got '" + v + "'");
}

std::vector<double> YamlSection::list(const std::string& name, std::size_t size_or_zero) {
  const YAML::Node n = node_[name];
  seen_.insert(name);
  if (!n.IsSequence())
    fail(n, full(name), "expected a list of numbers");
  if (size_or_zero > 0 && n.size() != size_or_zero)
    fail(n, full(name),
         "expected " + std::to_string(size_or_zero) + " numbers, got " + std::to_string(n.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v))
      fail(n[i], full(name) + "[" + std::to_string(i) + "]",
           "expected a finite number, got '" + yamlNodeText(n[i]) + "'");
    out.push_back(v);
  }
  return out;
}

Eigen::Vector3d YamlSection::vec3(const std::string& name, const Eigen::Vector3d& value) {
  if (!has(name))
    return value;
  const std::vector<double> v = list(name, 3);
  return {v[0], v[1], v[2]};
}

std::string YamlSection::path(const std::string& name, const std::string& base_dir) {
  std::string p = string(name, "");
  if (p.empty())
    return p;
  std::filesystem::path fp(p);
  const bool relative = fp.is_relative();
  if (relative)
    fp = std::filesystem::path(base_dir) / fp;
  // Absolute, so the message and every later use name the file the program actually looked for
  // (a copied scenario's "../policies/x.json" is otherwise relative to an unknown folder).
  fp = std::filesystem::absolute(fp).lexically_normal();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(fp, ec)) {
    std::string where;
    if (relative) {
      std::filesystem::path dir = std::filesystem::absolute(base_dir).lexically_normal();
      if (dir.filename().empty())  // "/a/b/." normalises to "/a/b/"
        dir = dir.parent_path();
      where = " (the value '" + p + "' is relative to the file's folder " + dir.string() + ")";
    }
    fail(name, "file not found: " + fp.string() + where);
  }
  return fp.string();
}

void YamlSection::finish() const {
  if (!node_)
    return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!seen_.count(k)) {
      std::string known;
      for (const auto& s : seen_)
        known += (known.empty() ? "" : ", ") + s;
      fail(kv.first, full(k), "unknown key (expected one of: " + known + ")");
    }
  }
}

}  // namespace armscye
