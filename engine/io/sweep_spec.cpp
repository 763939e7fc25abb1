#include "engine/io/sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "engine/io/csv_table.hpp"
#include "engine/io/fnv1a.hpp"
#include "engine/io/yaml_reader.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

std::string formatNumber(double v, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  std::string s = buf;
  return s == "-0" ? "0" : s;
}

std::string scalar(const YamlSection& ctx, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar())
    ctx.fail(n, key, "expected a scalar (number, bool or string)");
  return n.Scalar();
}

// A required key of a map section.
void require(const YamlSection& map, const std::string& name) {
  if (!map.node()[name])
    map.fail(map.node(), map.full(name), "missing");
}

void checkDottedKey(const YamlSection& ctx, const YAML::Node& at, const std::string& key,
                    const std::string& where) {
  if (key.empty() || key.front() == '.' || key.back() == '.' ||
      key.find("..") != std::string::npos) {
    ctx.fail(at, where,
             "expected a dotted key path like 'posture.elbow_angle_deg', got '" + key + "'");
  }
}

/// One axis entry (values | range | random).
SweepAxis parseAxis(const YamlSection& parent, const YAML::Node& n, const std::string& where,
                    std::int64_t spec_seed) {
  if (!n.IsMap())
    parent.fail(n, where, "expected a map with 'key' and one of values, range, random");
  YamlSection s(n, parent.source(), where);
  require(s, "key");
  SweepAxis axis;
  axis.key = s.string("key", "");
  checkDottedKey(s, n["key"], axis.key, s.full("key"));
  const int kinds =
      (s.has("values") ? 1 : 0) + (s.has("range") ? 1 : 0) + (s.has("random") ? 1 : 0);
  if (kinds != 1)
    s.fail(n, where, "expected exactly one of values, range, random");

  if (const YAML::Node v = n["values"]) {
    if (!v.IsSequence() || v.size() == 0)
      s.fail(v, s.full("values"), "expected a non-empty list of scalars");
    for (std::size_t i = 0; i < v.size(); ++i)
      axis.values.push_back(scalar(s, v[i], s.full("values") + "[" + std::to_string(i) + "]"));
  } else if (n["range"]) {
    if (!n["range"].IsMap())
      s.fail(n["range"], s.full("range"), "expected a map {start, stop, step}");
    YamlSection r = s.sub("range");
    for (const char* k : {"start", "stop", "step"})
      require(r, k);
    const double start = r.number("start", 0.0);
    const double stop = r.number("stop", 0.0);
    const double step = r.number("step", 0.0);
    r.finish();
    if (!(step > 0.0))
      r.fail("step", "expected a positive number");
    if (stop < start)
      r.fail("stop", "expected stop >= start");
    // The small tolerance keeps a stop that lies on the grid despite rounding (0.1 steps).
    // Checked as a double first: a huge span would overflow the integer cast.
    const double span = std::floor((stop - start) / step + 1e-9);
    if (!(span < 100000.0))
      r.fail(r.node(), s.full("range"), "more than 100000 values");
    const auto count = static_cast<std::int64_t>(span) + 1;
    for (std::int64_t i = 0; i < count; ++i)
      axis.values.push_back(formatNumber(start + static_cast<double>(i) * step, 12));
  } else {
    if (!n["random"].IsMap())
      s.fail(n["random"], s.full("random"), "expected a map {min, max, count, log, integer}");
    YamlSection r = s.sub("random");
    for (const char* k : {"min", "max", "count"})
      require(r, k);
    const double lo = r.number("min", 0.0);
    const double hi = r.number("max", 0.0);
    const std::int64_t count = r.integer("count", 1, 1, 100000);
    const bool log_scale = r.boolean("log", false);
    const bool as_int = r.boolean("integer", false);
    r.finish();
    if (hi < lo)
      r.fail("max", "expected max >= min");
    if (log_scale && !(lo > 0.0))
      r.fail("min", "expected min > 0 with log: true");
    // mt19937_64 is fully specified by the standard and the mapping to [0, 1) is ours, so the
    // samples are the same on every platform for the same spec seed and key.
    std::mt19937_64 rng(static_cast<std::uint64_t>(spec_seed) ^ fnv1a(axis.key));
    for (std::int64_t i = 0; i < count; ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      double x = log_scale ? std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)))
                           : lo + u * (hi - lo);
      if (as_int)
        x = std::round(x);
      axis.values.push_back(formatNumber(x, 6));
    }
  }
  s.finish();
  return axis;
}

bool endsWithFile(const std::string& key) {
  return key.size() >= 4 && key.compare(key.size() - 4, 4, "file") == 0;
}

/// Rewrites relative values of "*file" keys to absolute paths under `dir` (recursive). `node` is
/// a handle into the tree it rewrites, hence a non-const reference.
void absolutizeFiles(YAML::Node& node, const fs::path& dir) {
  if (node.IsMap()) {
    for (auto kv : node) {
      const std::string k = kv.first.Scalar();
      if (endsWithFile(k) && kv.second.IsScalar() && !kv.second.Scalar().empty()) {
        const fs::path p(kv.second.Scalar());
        if (p.is_relative())
          kv.second = (dir / p).lexically_normal().string();
      } else {
        absolutizeFiles(kv.second, dir);
      }
    }
  } else if (node.IsSequence()) {
    for (auto child : node)
      absolutizeFiles(child, dir);
  }
}

// The spec's keys above its axes: name, base, repeats, seed, timeout, render and fixed keys.
void parseSpecKeys(YamlSection& top, const YAML::Node& root, const fs::path& path,
                   SweepSpec& spec) {
  const YamlSection& ctx = top;
  spec.spec_path = fs::absolute(path).lexically_normal();
  spec.name = top.string("name", path.stem().string());
  (void)top.string("description", "");
  require(top, "base");
  const fs::path base_path(top.string("base", ""));
  spec.base_scenario =
      (base_path.is_absolute() ? base_path : spec.spec_path.parent_path() / base_path)
          .lexically_normal();
  spec.repeats = top.integer("repeats", spec.repeats, 1, 100000);
  if (top.has("seed")) {
    // an int64 written as an integer; beyond 2^53 a double would round it
    spec.seed_source = "spec";
    try {
      spec.seed = root["seed"].as<std::int64_t>();
    } catch (const YAML::Exception&) {
      top.fail("seed", "expected an integer, got '" + yamlNodeText(root["seed"]) + "'");
    }
  }
  if (top.has("seed_key")) {
    spec.seed_key = top.string("seed_key", spec.seed_key);
    checkDottedKey(ctx, root["seed_key"], spec.seed_key, "seed_key");
  }
  spec.episode_timeout_s = top.number("episode_timeout_s", spec.episode_timeout_s);
  if (top.has("episode_timeout_s") && !(spec.episode_timeout_s > 0.0))
    top.fail("episode_timeout_s", "expected a positive number");
  spec.render = top.choice("render", spec.render, {"none", "snapshots", "video"});
  if (top.has("fixed")) {
    const YAML::Node f = root["fixed"];
    if (!f.IsMap())
      top.fail(f, "fixed", "expected a map of dotted keys to scalars");
    for (const auto& kv : f) {
      const std::string k = kv.first.as<std::string>();
      checkDottedKey(ctx, kv.first, k, "fixed." + k);
      spec.fixed.emplace_back(k, scalar(ctx, kv.second, "fixed." + k));
    }
  }
}

// A `zip:` entry of the axes: axes of equal length that advance together, as zip group `group`.
void parseZip(const YamlSection& ctx, const YAML::Node& a, const std::string& where,
              const fs::path& path, int group, SweepSpec& spec) {
  YamlSection zs(a, path.string(), where);
  (void)zs.has("zip");
  zs.finish();
  const YAML::Node z = a["zip"];
  if (!z.IsSequence() || z.size() < 1)
    ctx.fail(z, where + ".zip", "expected a non-empty list of axes");
  std::size_t n_values = 0;
  for (std::size_t j = 0; j < z.size(); ++j) {
    const std::string w = where + ".zip[" + std::to_string(j) + "]";
    SweepAxis axis = parseAxis(ctx, z[j], w, spec.seed);
    if (j == 0)
      n_values = axis.values.size();
    else if (axis.values.size() != n_values)
      ctx.fail(z[j], w,
               "zipped axes need equal lengths: " + std::to_string(n_values) + " vs " +
                   std::to_string(axis.values.size()));
    axis.zip_group = group;
    spec.axes.push_back(std::move(axis));
  }
}

}  // namespace

SweepSpec parseSweepSpec(const std::string& yaml_text, const fs::path& path) {
  const YAML::Node root = parseYaml(yaml_text, path.string());
  if (!root.IsMap())
    throw InputError(path.string() + ": expected a YAML map with 'base' and 'axes'");
  YamlSection top(root, path.string(), "");
  const YamlSection& ctx = top;

  SweepSpec spec;
  parseSpecKeys(top, root, path, spec);

  (void)top.has("axes");
  top.finish();
  require(top, "axes");
  const YAML::Node axes = root["axes"];
  if (!axes.IsSequence())
    ctx.fail(axes, "axes", "expected a list of axes");
  int zip_groups = 0;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const std::string where = "axes[" + std::to_string(i) + "]";
    const YAML::Node a = axes[i];
    if (a.IsMap() && a["zip"])
      parseZip(ctx, a, where, path, zip_groups++, spec);
    else
      spec.axes.push_back(parseAxis(ctx, a, where, spec.seed));
  }

  // The same key twice (or the seed key swept) would make jobs collide or override each other.
  std::set<std::string> keys;
  for (const auto& a : spec.axes) {
    if (!keys.insert(a.key).second || a.key == spec.seed_key)
      throw InputError(path.string() + ": axes: key '" + a.key +
                       "' appears twice (or is the seed key)");
  }
  return spec;
}

SweepSpec loadSweepSpec(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path.string() + ": cannot open sweep spec");
  std::stringstream ss;
  ss << in.rdbuf();
  SweepSpec spec = parseSweepSpec(ss.str(), path);
  applyBaseSeed(spec, loadBaseScenario(spec));  // fails early with the spec's name in view
  return spec;
}

std::optional<std::string> dottedScalar(const YAML::Node& root, const std::string& dotted_key) {
  YAML::Node node = root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted_key.find('.', start);
    if (!node.IsMap())
      return std::nullopt;
    const YAML::Node child = node[dotted_key.substr(start, dot - start)];
    if (!child)
      return std::nullopt;
    if (dot == std::string::npos)
      return child.IsScalar() ? std::optional<std::string>(child.Scalar()) : std::nullopt;
    node.reset(child);
    start = dot + 1;
  }
}

void applyBaseSeed(SweepSpec& spec, const YAML::Node& base) {
  spec.base_seed.reset();
  if (const auto text = dottedScalar(base, spec.seed_key)) {
    YAML::Node n(*text);
    try {
      spec.base_seed = n.as<std::int64_t>();
    } catch (const YAML::Exception&) {
      throw InputError(spec.base_scenario.string() + ": " + spec.seed_key +
                       ": expected an integer seed (the sweep's repeats count up from it), got '" +
                       *text + "'");
    }
  }
  if (spec.seed_source != "spec") {
    spec.seed = spec.base_seed.value_or(1);
    spec.seed_source = spec.base_seed ? "base" : "default";
  }
}

YAML::Node loadBaseScenario(const SweepSpec& spec) {
  const std::string p = spec.base_scenario.string();
  if (!fs::exists(spec.base_scenario))
    throw InputError(spec.spec_path.string() + ": base: scenario '" + p + "' not found");
  YAML::Node base;
  try {
    base = YAML::LoadFile(p);
  } catch (const YAML::Exception& e) {
    throw InputError(p + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  if (!base.IsMap())
    throw InputError(p + ": expected the scenario to be a YAML map");
  return base;
}

std::string jobId(const std::vector<std::pair<std::string, std::string>>& params) {
  std::vector<std::string> lines;
  lines.reserve(params.size());
  for (const auto& [k, v] : params)
    lines.push_back(k + "=" + v + "\n");
  std::sort(lines.begin(), lines.end());
  std::string all;
  for (const auto& l : lines)
    all += l;
  char buf[17];
  // FNV-1a, then a 64-bit finaliser (MurmurHash3 fmix64): IDs of similar parameter sets spread.
  std::uint64_t h = fnv1a(all);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::vector<SweepJob> expandJobs(const SweepSpec& spec) {
  // Dimensions: each crossed axis alone, each zip group as one; in spec order.
  std::vector<std::vector<std::size_t>> dims;  // axis indices per dimension
  std::map<int, std::size_t> group_dim;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const int g = spec.axes[a].zip_group;
    if (g >= 0 && group_dim.count(g)) {
      dims[group_dim[g]].push_back(a);
      continue;
    }
    if (g >= 0)
      group_dim[g] = dims.size();
    dims.push_back({a});
  }
  std::size_t combos = 1;
  for (const auto& d : dims) {
    combos *= spec.axes[d.front()].values.size();
    if (combos > 10000000)
      throw InputError(spec.spec_path.string() + ": axes: more than 10^7 combinations");
  }

  std::vector<SweepJob> jobs;
  jobs.reserve(combos * static_cast<std::size_t>(spec.repeats));
  std::set<std::string> ids;
  std::vector<std::size_t> at(dims.size(), 0);  // odometer, last dimension fastest
  for (std::size_t c = 0; c < combos; ++c) {
    std::vector<std::pair<std::string, std::string>> params;
    for (std::size_t d = 0; d < dims.size(); ++d) {
      for (const std::size_t a : dims[d])
        params.emplace_back(spec.axes[a].key, spec.axes[a].values[at[d]]);
    }
    for (int r = 0; r < spec.repeats; ++r) {
      SweepJob job;
      job.index = jobs.size();
      job.params = params;
      job.repeat = r;
      job.seed = spec.seed + r;
      // The ID covers everything that makes the job's scenario differ from the base.
      auto all = params;
      for (const auto& f : spec.fixed)
        all.emplace_back("fixed." + f.first, f.second);
      all.emplace_back(spec.seed_key, std::to_string(job.seed));
      job.id = jobId(all);
      if (!ids.insert(job.id).second)
        throw InputError(spec.spec_path.string() + ": axes: two jobs with the same " +
                         "parameters (repeated axis values?)");
      jobs.push_back(std::move(job));
    }
    for (std::size_t d = dims.size(); d-- > 0;) {
      if (++at[d] < spec.axes[dims[d].front()].values.size())
        break;
      at[d] = 0;
    }
  }
  return jobs;
}

void setDottedKey(YAML::Node& root, const std::string& dotted_key, const std::string& value_text) {
  YAML::Node node = root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted_key.find('.', start);
    const std::string part = dotted_key.substr(start, dot - start);
    if (!node.IsMap() && !node.IsNull())
      throw InputError("scenario key '" + dotted_key + "': '" + dotted_key.substr(0, start - 1) +
                       "' is not a map");
    if (dot == std::string::npos) {
      node[part] = value_text;
      return;
    }
    YAML::Node child = node[part];
    if (!child || child.IsNull()) {
      node[part] = YAML::Node(YAML::NodeType::Map);
      child = node[part];
    }
    node.reset(child);
    start = dot + 1;
  }
}

YAML::Node jobScenario(const SweepSpec& spec, const YAML::Node& base, const SweepJob& job) {
  YAML::Node s = YAML::Clone(base);
  try {
    for (const auto& [k, v] : spec.fixed)
      setDottedKey(s, k, v);
    for (const auto& [k, v] : job.params)
      setDottedKey(s, k, v);
    setDottedKey(s, spec.seed_key, std::to_string(job.seed));
  } catch (const InputError& e) {
    throw InputError(spec.base_scenario.string() + ": " + e.what());
  }
  absolutizeFiles(s, spec.base_scenario.parent_path());
  return s;
}

Shard parseShard(const std::string& text) {
  int i = -1, n = -1;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n)
    throw InputError("--shard: expected I/N with 0 <= I < N, got '" + text + "'");
  return {i, n};
}

std::vector<SweepJob> shardJobs(const std::vector<SweepJob>& jobs, const Shard& shard) {
  std::vector<SweepJob> out;
  for (const auto& j : jobs) {
    if (static_cast<int>(j.index % static_cast<std::size_t>(shard.count)) == shard.index)
      out.push_back(j);
  }
  return out;
}

}  // namespace armscye
