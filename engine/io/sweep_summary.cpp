#include "engine/io/sweep_summary.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "engine/io/csv_table.hpp"

namespace armscye {

nlohmann::json typedParamValue(const std::string& text) {
  if (text == "true" || text == "false")
    return text == "true";
  const char* first = text.data();
  const char* last = text.data() + text.size();
  long long i = 0;
  if (const auto r = std::from_chars(first, last, i); r.ec == std::errc() && r.ptr == last)
    return i;
  double d = 0.0;
  if (const auto r = std::from_chars(first, last, d);
      r.ec == std::errc() && r.ptr == last && std::isfinite(d))
    return d;
  return text;
}

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One text per value, whether the line holds it typed (60, true) or as text ("60"), so a
// sweep's older string-valued lines and its typed ones fall into the same cells.
std::string paramText(const json& j) {
  const json t = j.is_string() ? typedParamValue(j.get<std::string>()) : j;
  return t.is_string() ? t.get<std::string>() : t.dump();
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos)
    return s;
  std::string q = "\"";
  for (const char c : s)
    q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void add(SummaryCell& cell, const std::string& label, const std::string& success_label) {
  ++cell.n;
  if (label == success_label)
    ++cell.successes;
  ++cell.labels[label];
}

/// Value order of one axis: the spec's list, then values only the results have.
std::vector<std::string> valueOrder(const SweepAxis& axis, const std::vector<json>& results) {
  std::vector<std::string> order;
  for (const std::string& v : axis.values)
    order.push_back(paramText(json(v)));
  std::set<std::string> known(order.begin(), order.end());
  for (const auto& r : results) {
    if (r.contains("params") && r["params"].contains(axis.key)) {
      const std::string v = paramText(r["params"][axis.key]);
      if (known.insert(v).second)
        order.push_back(v);
    }
  }
  return order;
}

std::string statsColumns(const SweepSummary& s, const SummaryCell& c) {
  const WilsonInterval w = wilsonInterval(c.successes, c.n);
  std::string row = std::to_string(c.n) + "," + std::to_string(c.successes) + "," +
                    num(c.successRate()) + "," + num(w.low) + "," + num(w.high);
  for (const auto& l : s.labels) {
    const auto it = c.labels.find(l);
    row += ',';
    row += std::to_string(it == c.labels.end() ? 0 : it->second);
  }
  return row;
}

void writeText(const fs::path& path, const std::string& text) {
  writeFileAtomic(path.string(), text);
}

}  // namespace

WilsonInterval wilsonInterval(std::size_t successes, std::size_t n, double z) {
  if (n == 0)
    return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(successes) / nn;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string fileSafeKey(const std::string& key) {
  std::string s = key;
  for (char& c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok)
      c = '_';
  }
  return s;
}

SweepSummary summarizeResults(const std::vector<json>& results, const std::vector<SweepAxis>& axes,
                              const std::string& success_label) {
  SweepSummary s;
  s.success_label = success_label;
  std::set<std::string> labels;
  for (const auto& r : results) {
    const std::string label = r.value("label", std::string("unknown"));
    labels.insert(label);
    add(s.overall, label, success_label);
  }
  if (labels.count(success_label))
    s.labels.push_back(success_label);
  for (const auto& l : labels) {
    if (l != success_label)
      s.labels.push_back(l);
  }

  std::vector<std::vector<std::string>> orders;
  orders.reserve(axes.size());
  for (const auto& a : axes)
    orders.push_back(valueOrder(a, results));
  const auto value_of = [](const json& r, const std::string& key, std::string& out) {
    if (!r.contains("params") || !r["params"].contains(key))
      return false;
    out = paramText(r["params"][key]);
    return true;
  };

  // Per axis: one cell per value.
  for (std::size_t a = 0; a < axes.size(); ++a) {
    SummaryTable t;
    t.keys = {axes[a].key};
    for (const auto& v : orders[a]) {
      SummaryCell cell;
      cell.values = {v};
      std::string x;
      for (const auto& r : results) {
        if (value_of(r, axes[a].key, x) && x == v)
          add(cell, r.value("label", std::string("unknown")), success_label);
      }
      if (cell.n)
        t.cells.push_back(std::move(cell));
    }
    s.per_axis.push_back(std::move(t));
  }

  // Per pair of axes (zipped axes move together: their pair table says nothing new).
  for (std::size_t a = 0; a < axes.size(); ++a) {
    for (std::size_t b = a + 1; b < axes.size(); ++b) {
      if (axes[a].zip_group >= 0 && axes[a].zip_group == axes[b].zip_group)
        continue;
      SummaryTable t;
      t.keys = {axes[a].key, axes[b].key};
      std::map<std::pair<std::string, std::string>, SummaryCell> cells;
      std::string x, y;
      for (const auto& r : results) {
        if (value_of(r, axes[a].key, x) && value_of(r, axes[b].key, y))
          add(cells[{x, y}], r.value("label", std::string("unknown")), success_label);
      }
      for (const auto& va : orders[a]) {
        for (const auto& vb : orders[b]) {
          const auto it = cells.find({va, vb});
          if (it == cells.end())
            continue;
          it->second.values = {va, vb};
          t.cells.push_back(it->second);
        }
      }
      s.per_pair.push_back(std::move(t));
    }
  }
  return s;
}

std::vector<SweepAxis> sweepAxes(const fs::path& dir, const std::vector<json>& results) {
  std::vector<SweepAxis> axes;
  std::ifstream in(dir / "sweep.json");
  if (in) {
    const json m = json::parse(in, nullptr, false);
    if (m.is_discarded() || !m.contains("axes") || !m["axes"].is_array())
      throw InputError((dir / "sweep.json").string() + ": key 'axes': expected a list of axes");
    for (const auto& a : m["axes"]) {
      SweepAxis axis;
      axis.key = a.value("key", std::string());
      axis.zip_group = a.value("zip_group", -1);
      if (a.contains("values") && a["values"].is_array()) {
        for (const auto& v : a["values"])
          axis.values.push_back(paramText(v));
      }
      axes.push_back(std::move(axis));
    }
    return axes;
  }
  std::set<std::string> keys;
  for (const auto& r : results) {
    if (r.contains("params") && r["params"].is_object()) {
      for (const auto& [k, v] : r["params"].items()) {
        if (keys.insert(k).second)
          axes.push_back(SweepAxis{k, {}, -1});
      }
    }
  }
  return axes;
}

std::vector<fs::path> writeSummaryCsv(const SweepSummary& s, const fs::path& out_dir) {
  fs::create_directories(out_dir);
  std::vector<fs::path> written;
  std::string label_cols;
  for (const auto& l : s.labels)
    label_cols.append(",").append(csvCell(l));
  const std::string stats_header =
      "n,successes,success_rate,wilson95_low,wilson95_high" + label_cols + "\n";

  // Overall outcomes and the failure breakdown.
  const double n = static_cast<double>(s.overall.n);
  std::string overall = "label,count,fraction\n";
  std::string failures = "label,count,fraction_of_failures,fraction_of_jobs\n";
  const double n_fail = static_cast<double>(s.overall.n - s.overall.successes);
  for (const auto& l : s.labels) {
    const double c = static_cast<double>(s.overall.labels.at(l));
    overall += csvCell(l) + "," + std::to_string(s.overall.labels.at(l)) + "," + num(c / n) + "\n";
    if (l != s.success_label) {
      failures += csvCell(l) + "," + std::to_string(s.overall.labels.at(l)) + "," +
                  num(c / n_fail) + "," + num(c / n) + "\n";
    }
  }
  written.push_back(out_dir / "overall.csv");
  writeText(written.back(), overall);
  written.push_back(out_dir / "failures.csv");
  writeText(written.back(), failures);

  for (const auto& t : s.per_axis) {
    std::string text = csvCell(t.keys[0]) + "," + stats_header;
    for (const auto& c : t.cells)
      text += csvCell(c.values[0]) + "," + statsColumns(s, c) + "\n";
    written.push_back(out_dir /
                      (std::string("axis_").append(fileSafeKey(t.keys[0])).append(".csv")));
    writeText(written.back(), text);
  }
  for (const auto& t : s.per_pair) {
    std::string text = csvCell(t.keys[0]) + "," + csvCell(t.keys[1]) + "," + stats_header;
    for (const auto& c : t.cells)
      text += csvCell(c.values[0]) + "," + csvCell(c.values[1]) + "," + statsColumns(s, c) + "\n";
    written.push_back(out_dir / (std::string("pair_")
                                     .append(fileSafeKey(t.keys[0]))
                                     .append("__")
                                     .append(fileSafeKey(t.keys[1]))
                                     .append(".csv")));
    writeText(written.back(), text);
  }
  return written;
}

}  // namespace armscye

namespace armscye {
namespace {

// A CSV cell of a scalar JSON value: numbers in their shortest round-trip form, booleans as
// true/false, text quoted where needed; anything else (null, lists, maps) is empty.
std::string jsonCell(const json& v) {
  if (v.is_boolean())
    return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer() || v.is_number_unsigned())
    return v.dump();
  if (v.is_number_float()) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v.get<double>());
    return std::string(buf, r.ptr);
  }
  if (v.is_string())
    return csvCell(v.get<std::string>());
  return "";
}

}  // namespace

std::filesystem::path writeJobsCsv(const std::vector<json>& results, const fs::path& path) {
  // The columns: the union of parameter and scalar metric keys, in sorted order.
  std::set<std::string> param_keys, metric_keys;
  for (const json& r : results) {
    if (r.contains("params") && r["params"].is_object())
      for (const auto& [k, v] : r["params"].items())
        param_keys.insert(k);
    if (r.contains("metrics") && r["metrics"].is_object())
      for (const auto& [k, v] : r["metrics"].items())
        if (v.is_primitive() && !v.is_null())
          metric_keys.insert(k);
  }
  const std::vector<std::string> fixed = {"job_id",
                                          "seed",
                                          "label",
                                          "exit_code",
                                          "signal",
                                          "episode_wall_time_s",
                                          "process_wall_time_s"};
  std::string text;
  for (const std::string& c : fixed) {
    if (!text.empty())
      text += ',';
    text += c;
  }
  for (const std::string& k : param_keys)
    text.append(",").append(csvCell(k));
  for (const std::string& k : metric_keys)
    text.append(",").append(csvCell(k));
  text += "\n";
  const json none;
  for (const json& r : results) {
    std::string row;
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      if (i)
        row += ',';
      row += jsonCell(r.contains(fixed[i]) ? r[fixed[i]] : none);
    }
    for (const std::string& k : param_keys) {
      const bool has = r.contains("params") && r["params"].contains(k);
      row.append(",").append(jsonCell(has ? typedParamValue(paramText(r["params"][k])) : none));
    }
    for (const std::string& k : metric_keys) {
      const bool has =
          r.contains("metrics") && r["metrics"].is_object() && r["metrics"].contains(k);
      row.append(",").append(jsonCell(has ? r["metrics"][k] : none));
    }
    text += row + "\n";
  }
  fs::create_directories(path.parent_path());
  writeText(path, text);
  return path;
}

}  // namespace armscye
