#include "engine/io/job_inputs.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "engine/io/errors.hpp"
#include "engine/io/fnv1a.hpp"

namespace armscye {
namespace {

namespace fs = std::filesystem;

std::string hex64(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool endsWithFile(const std::string& key) {
  return key.size() >= 4 && key.compare(key.size() - 4, 4, "file") == 0;
}

/// Key path and value of every scalar under a key ending in "file".
void namedFiles(const YAML::Node& node, const std::string& prefix,
                std::vector<std::pair<std::string, std::string>>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string k = kv.first.Scalar();
      const std::string path = prefix.empty() ? k : prefix + "." + k;
      if (endsWithFile(k) && kv.second.IsScalar() && !kv.second.Scalar().empty())
        out.emplace_back(path, kv.second.Scalar());
      else
        namedFiles(kv.second, path, out);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      namedFiles(node[i], prefix + "[" + std::to_string(i) + "]", out);
  }
}

}  // namespace

std::string hashText(const std::string& text) {
  return hex64(fnv1a(text));
}

std::string fileContentHash(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path.string() + ": cannot read the file to hash its content");
  std::uint64_t h = kFnv1aOffsetBasis;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0)
    fnv1aAppend(h, buf, static_cast<std::size_t>(in.gcount()));
  return hex64(h);
}

const std::string& FileHashCache::get(const std::string& path) {
  const auto it = hashes_.find(path);
  if (it != hashes_.end())
    return it->second;
  std::string h = "missing";
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    try {
      h = fileContentHash(path);
    } catch (const InputError&) {
      h = "missing";
    }
  }
  return hashes_.emplace(path, h).first->second;
}

nlohmann::json JobInputs::toJson() const {
  nlohmann::json f = nlohmann::json::object();
  for (const auto& [path, h] : files)
    f[path] = h;
  return {{"scenario", scenario}, {"files", f}, {"program", program}};
}

JobInputs jobInputs(const std::string& scenario_text, const YAML::Node& scenario,
                    const std::string& program_hash, FileHashCache& files) {
  JobInputs in;
  in.scenario = hashText(scenario_text);
  in.program = program_hash;
  std::vector<std::pair<std::string, std::string>> named;
  namedFiles(scenario, "", named);
  for (const auto& [key, path] : named)
    in.files.emplace_back(path, files.get(path));
  std::sort(in.files.begin(), in.files.end());
  in.files.erase(std::unique(in.files.begin(), in.files.end()), in.files.end());
  std::string all = "scenario " + in.scenario + "\nprogram " + in.program + "\n";
  for (const auto& [path, h] : in.files)
    all += "file " + path + " " + h + "\n";
  in.hash = hashText(all);
  return in;
}

std::string inputsDifference(const nlohmann::json& recorded, const JobInputs& now) {
  if (!recorded.is_object())
    return "it was recorded before results kept their inputs";
  std::vector<std::string> parts;
  const auto field = [&](const char* k) {
    return recorded.contains(k) && recorded[k].is_string() ? recorded[k].get<std::string>()
                                                           : std::string();
  };
  if (field("scenario") != now.scenario)
    parts.emplace_back("the scenario changed (base, fixed keys or values)");
  const nlohmann::json files = recorded.contains("files") && recorded["files"].is_object()
                                   ? recorded["files"]
                                   : nlohmann::json::object();
  for (const auto& [path, h] : now.files) {
    if (!files.contains(path))
      parts.push_back("it did not name " + path);
    else if (files[path] != h)
      parts.push_back(path + (h == "missing" ? " is missing now" : " changed"));
  }
  if (field("program") != now.program)
    parts.emplace_back("the episode program changed (another build or version)");
  std::string out;
  for (const auto& p : parts)
    out += (out.empty() ? "" : "; ") + p;
  return out;
}

}  // namespace armscye
