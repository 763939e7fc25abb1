#include "engine/io/model_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/io/csv_table.hpp"

namespace armscye {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& what) {
  throw InputError(path + ": key '" + key + "': " + what);
}

const json& require(const json& j, const std::string& key, const std::string& path,
                    const std::string& prefix) {
  if (!j.is_object() || !j.contains(key))
    fail(path, prefix + key, "missing");
  return j.at(key);
}

double number(const json& j, const std::string& path, const std::string& key) {
  if (!j.is_number())
    fail(path, key, "expected a number, got " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v))
    fail(path, key, "expected a finite number");
  return v;
}

Eigen::VectorXd vector(const json& j, const std::string& path, const std::string& key,
                       Eigen::Index n = -1) {
  if (!j.is_array() || (n >= 0 && static_cast<Eigen::Index>(j.size()) != n)) {
    fail(path, key,
         "expected an array" + (n >= 0 ? " of " + std::to_string(n) + " numbers" : std::string()));
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    v(static_cast<Eigen::Index>(i)) = number(j[i], path, key + "[" + std::to_string(i) + "]");
  }
  return v;
}

json toJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

json gmmObject(const NamedGmm& m) {
  json j;
  j["columns"] = m.columns;
  j["weights"] = toJson(m.gmm.weights);
  j["means"] = json::array();
  j["covariances"] = json::array();
  for (int k = 0; k < m.gmm.numComponents(); ++k) {
    j["means"].push_back(toJson(m.gmm.means.row(k).transpose()));
    json c = json::array();
    const Eigen::MatrixXd& s = m.gmm.covariances[static_cast<std::size_t>(k)];
    for (Eigen::Index r = 0; r < s.rows(); ++r)
      c.push_back(toJson(s.row(r).transpose()));
    j["covariances"].push_back(c);
  }
  return j;
}

NamedGmm gmmFromObject(const json& j, const std::string& path, const std::string& prefix) {
  NamedGmm m;
  const json& cols = require(j, "columns", path, prefix);
  if (!cols.is_array() || cols.empty())
    fail(path, prefix + "columns", "expected an array of names");
  for (const json& c : cols) {
    if (!c.is_string())
      fail(path, prefix + "columns", "expected strings");
    m.columns.push_back(c.get<std::string>());
  }
  const auto d = static_cast<Eigen::Index>(m.columns.size());
  m.gmm.weights = vector(require(j, "weights", path, prefix), path, prefix + "weights");
  const Eigen::Index k = m.gmm.weights.size();
  if (k < 1)
    fail(path, prefix + "weights", "expected at least one component");
  const json& means = require(j, "means", path, prefix);
  if (!means.is_array() || static_cast<Eigen::Index>(means.size()) != k) {
    fail(path, prefix + "means",
         "expected " + std::to_string(k) + " x " + std::to_string(d) +
             " array (K from weights, D from columns)");
  }
  m.gmm.means.resize(k, d);
  for (Eigen::Index i = 0; i < k; ++i) {
    m.gmm.means.row(i) = vector(means[static_cast<std::size_t>(i)], path,
                                prefix + "means[" + std::to_string(i) + "]", d)
                             .transpose();
  }
  const json& covs = require(j, "covariances", path, prefix);
  if (!covs.is_array() || static_cast<Eigen::Index>(covs.size()) != k) {
    fail(path, prefix + "covariances",
         "expected " + std::to_string(k) + " x " + std::to_string(d) + " x " + std::to_string(d) +
             " array");
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    const std::string key = prefix + "covariances[" + std::to_string(i) + "]";
    const json& c = covs[static_cast<std::size_t>(i)];
    if (!c.is_array() || static_cast<Eigen::Index>(c.size()) != d) {
      fail(path, key, "expected " + std::to_string(d) + " x " + std::to_string(d) + " array");
    }
    Eigen::MatrixXd s(d, d);
    for (Eigen::Index r = 0; r < d; ++r) {
      s.row(r) =
          vector(c[static_cast<std::size_t>(r)], path, key + "[" + std::to_string(r) + "]", d)
              .transpose();
    }
    m.gmm.covariances.push_back(s);
  }
  try {
    validateGmm(m.gmm);
  } catch (const std::invalid_argument& e) {
    fail(path, prefix.empty() ? "covariances" : prefix.substr(0, prefix.size() - 1), e.what());
  }
  return m;
}

json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InputError(path + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number no double holds (1e999)
    throw InputError(path + ": not valid JSON: " + e.what());
  }
}

void checkHeader(const json& j, const std::string& path, const std::string& type) {
  const json& v = require(j, "format_version", path, "");
  if (!v.is_number_integer() || v.get<int>() != kModelFormatVersion) {
    fail(path, "format_version",
         "version " + v.dump() + " not supported (expected " + std::to_string(kModelFormatVersion) +
             ")");
  }
  const json& t = require(j, "type", path, "");
  if (!t.is_string() || (!type.empty() && t.get<std::string>() != type)) {
    fail(path, "type", "expected \"" + type + "\", got " + t.dump());
  }
}

void checkColumns(const NamedGmm& m, const std::vector<std::string>& expected,
                  const std::string& path, const std::string& key) {
  if (m.columns != expected) {
    std::string e;
    for (const auto& c : expected)
      e += (e.empty() ? "" : ",") + c;
    fail(path, key + ".columns", "expected [" + e + "]");
  }
}

void writeText(const std::string& path, const json& j) {
  writeFileAtomic(path, j.dump(1) + "\n");
}

json vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

const std::vector<std::string>& dressingGmmColumns(const std::string& output) {
  static const std::vector<std::string> l = {"s", "psi", "delta_l"};
  static const std::vector<std::string> t = {"s", "psi", "delta_theta"};
  static const std::vector<std::string> z = {"s", "psi", "dz"};
  return output == "delta_l" ? l : output == "delta_theta" ? t : z;
}

const std::vector<std::string>& tpGmmColumns() {
  static const std::vector<std::string> c = {"tau", "x", "y", "z"};
  return c;
}

void writeGmmJson(const std::string& path, const NamedGmm& model) {
  validateGmm(model.gmm);
  if (static_cast<int>(model.columns.size()) != model.gmm.dimension()) {
    throw std::invalid_argument("writeGmmJson: one column name per dimension required");
  }
  json j;
  j["format_version"] = kModelFormatVersion;
  j["type"] = "gmm";
  j.update(gmmObject(model));
  writeText(path, j);
}

NamedGmm readGmmJson(const std::string& path) {
  const json j = readJson(path);
  checkHeader(j, path, "gmm");
  return gmmFromObject(j, path, "");
}

void writePolicyJson(const std::string& path, const PolicyModel& model) {
  json j;
  j["format_version"] = kModelFormatVersion;
  if (const auto* m = std::get_if<DressingCoordinateModel>(&model)) {
    validateDressingCoordinateModel(*m);
    const DressingCoordinateParams& p = m->params;
    j["type"] = "dressing-coordinate-policy";
    j["parameters"] = {{"progress_rate", p.progress_rate},
                       {"s_target", p.s_target},
                       {"l_min", p.l_min},
                       {"l_max", p.l_max},
                       {"converged_tolerance", p.converged_tolerance},
                       {"v_hint", vec3(p.v_hint)},
                       {"arc_radius", p.curve.arc_radius},
                       {"max_arc_fraction", p.curve.max_arc_fraction},
                       {"straight_min_sin", p.curve.straight_min_sin},
                       {"plane_blend_sin", p.curve.plane_blend_sin}};
    j["gmms"]["delta_l"] = gmmObject({dressingGmmColumns("delta_l"), m->delta_l});
    j["gmms"]["delta_theta"] = gmmObject({dressingGmmColumns("delta_theta"), m->delta_theta});
    if (m->dz)
      j["gmms"]["dz"] = gmmObject({dressingGmmColumns("dz"), *m->dz});
  } else {
    const auto& t = std::get<TpGmmPolicyModel>(model);
    validateTpGmmPolicyModel(t);
    j["type"] = "tpgmm-policy";
    j["parameters"] = {{"duration", t.params.duration}, {"v_hint", vec3(t.params.v_hint)}};
    j["frames"] = json::array();
    for (int f = 0; f < t.model.numFrames(); ++f) {
      json o = {{"frame", kDressingTaskFrameNames[static_cast<std::size_t>(f)]}};
      o.update(gmmObject({tpGmmColumns(), t.model.frames[static_cast<std::size_t>(f)]}));
      j["frames"].push_back(o);
    }
  }
  writeText(path, j);
}

PolicyModel readPolicyJson(const std::string& path) {
  const json j = readJson(path);
  checkHeader(j, path, "");
  const std::string type = j.at("type").get<std::string>();
  const json& p = require(j, "parameters", path, "");
  auto num = [&](const std::string& key) {
    return number(require(p, key, path, "parameters."), path, "parameters." + key);
  };
  auto v3 = [&](const std::string& key) -> Eigen::Vector3d {
    return vector(require(p, key, path, "parameters."), path, "parameters." + key, 3);
  };
  if (type == "dressing-coordinate-policy") {
    DressingCoordinateModel m;
    m.params.progress_rate = num("progress_rate");
    m.params.s_target = num("s_target");
    m.params.l_min = num("l_min");
    m.params.l_max = num("l_max");
    m.params.converged_tolerance = num("converged_tolerance");
    m.params.v_hint = v3("v_hint");
    m.params.curve.arc_radius = num("arc_radius");
    m.params.curve.max_arc_fraction = num("max_arc_fraction");
    m.params.curve.straight_min_sin = num("straight_min_sin");
    // Optional: files written before the bend-plane blend existed keep the default, which
    // leaves every training posture (psi < 170 deg) unchanged.
    if (p.contains("plane_blend_sin"))
      m.params.curve.plane_blend_sin = num("plane_blend_sin");
    const json& g = require(j, "gmms", path, "");
    auto one = [&](const std::string& name) {
      const std::string key = "gmms." + name;
      NamedGmm n = gmmFromObject(require(g, name, path, "gmms."), path, key + ".");
      checkColumns(n, dressingGmmColumns(name), path, key);
      return n.gmm;
    };
    m.delta_l = one("delta_l");
    m.delta_theta = one("delta_theta");
    if (g.contains("dz"))
      m.dz = one("dz");
    try {
      validateDressingCoordinateModel(m);
    } catch (const std::invalid_argument& e) {
      fail(path, "parameters", e.what());
    }
    return m;
  }
  if (type == "tpgmm-policy") {
    TpGmmPolicyModel m;
    m.params.duration = num("duration");
    m.params.v_hint = v3("v_hint");
    const json& frames = require(j, "frames", path, "");
    if (!frames.is_array() || frames.size() != kDressingTaskFrames) {
      fail(path, "frames", "expected 3 frames (shoulder, elbow, hand)");
    }
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string key = "frames[" + std::to_string(f) + "]";
      const json& name = require(frames[f], "frame", path, key + ".");
      if (!name.is_string() || name.get<std::string>() != kDressingTaskFrameNames[f]) {
        fail(path, key + ".frame", "expected \"" + kDressingTaskFrameNames[f] + "\"");
      }
      NamedGmm n = gmmFromObject(frames[f], path, key + ".");
      checkColumns(n, tpGmmColumns(), path, key);
      m.model.frames.push_back(n.gmm);
    }
    try {
      validateTpGmmPolicyModel(m);
    } catch (const std::invalid_argument& e) {
      fail(path, "frames", e.what());
    }
    return m;
  }
  fail(path, "type",
       "expected \"dressing-coordinate-policy\" or \"tpgmm-policy\", got \"" + type + "\"");
}

std::unique_ptr<DressingPolicy> loadPolicy(const std::string& path) {
  PolicyModel m = readPolicyJson(path);
  if (auto* d = std::get_if<DressingCoordinateModel>(&m)) {
    return std::make_unique<DressingCoordinatePolicy>(std::move(*d));
  }
  return std::make_unique<TpGmmPolicy>(std::move(std::get<TpGmmPolicyModel>(m)));
}

}  // namespace armscye
