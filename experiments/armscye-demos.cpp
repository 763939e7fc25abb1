// armscye-demos: training demonstrations found *in the twin*.
// For each static training posture (the paper's mannequin elbow angles, Fig. 12) a cross-entropy
// search over a low-dimensional family of dressing paths — knots of (delta_l, delta_theta) in
// the dressing coordinate at five progress values from the forearm to past the shoulder, and
// the path's end s in [1, 1.5] — looks for a successful path of low length and low
// cloth-on-arm force. The family holds inner, outer and over-the-shoulder paths: delta_theta
// is free by up to 120 deg on either side of the arm, and l may grow 12 cm (a helper's hands
// stay within about a hand's breadth of the arm). Nothing about inner or outer strategies is coded
// in: whichever the search finds is what the physics of this twin rewards. Each candidate is one
// full episode (static arm, no stretch) run in its own child process, two at a time by
// default. The best path's executed gripper poses are written as a demonstration CSV in the
// dressing robot's base frame, with the static posture, exactly as a kinesthetic recording; a
// posture where no candidate succeeded gets its best try in rejected/ (not trained on).
// OUT/search/<name>.json records each posture's search; OUT/search.json collects them all, so
// a rerun of some postures (e.g. with a larger population) merges in.
//
//   armscye-demos --scenario assets/scenarios/demo_search.yaml --out out/demos
//                 [--postures 80.48,81.65,...] [--iterations 4] [--population 8] [--elite 3]
//                 [--seed 1] [--jobs 2] [--warm-start OUT/search.json]
//                 [--replay OUT/search.json]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/batch/process_pool.hpp"
#include "engine/episode/episode.hpp"
#include "engine/episode/scenario.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/demonstration_csv.hpp"

namespace {

using namespace armscye;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The path family: offsets at five progress knots (two past the shoulder joint, s = 1), held
// beyond the last, and the end of the path, the policy's s_target (the last parameter).
const std::vector<double> kKnotS = {0.3, 0.55, 0.8, 1.05, 1.3};
constexpr double kMinDeltaL = -0.04;       // [m]: closer would put the fingers on the skin
constexpr double kMaxDeltaL = 0.12;        // [m]
constexpr double kMaxDeltaTheta = 2.0944;  // [rad], 120 deg either way
constexpr double kMinEndS = 1.0;           // [-]: the shoulder joint
constexpr double kMaxEndS = 1.5;           // [-]: over the shoulder, onto the back
const std::size_t kDim = 2 * kKnotS.size() + 1;

KnotPath knotPath(const std::vector<double>& x) {
  KnotPath p;
  p.s = {0.0};
  p.delta_l = {0.0};
  p.delta_theta = {0.0};
  for (std::size_t i = 0; i < kKnotS.size(); ++i) {
    p.s.push_back(kKnotS[i]);
    p.delta_l.push_back(x[2 * i]);
    p.delta_theta.push_back(x[2 * i + 1]);
  }
  return p;
}

double endS(const std::vector<double>& x) {
  return x.back();
}

struct DemosConfig {
  std::string scenario_path;  ///< base scenario (static arm, no stretch); required
  /// Demonstration folder: never the shipped assets/demos by default (copy a search over them
  /// on purpose).
  std::string out = "out/demos";
  /// elbow angles of the training postures [deg]
  std::vector<double> postures = {80.48, 81.65, 87.49, 106.07, 131.13, 143.47, 149.3, 160.98};
  int iterations = 8;      ///< cross-entropy iterations
  int population = 24;     ///< candidates per iteration
  int elite = 6;           ///< elite candidates per iteration
  std::uint64_t seed = 1;  ///< search seed
  int jobs = 0;            ///< episodes side by side (0: all cores)
  std::string warm_start;  ///< search.json whose successful paths seed the first iteration
  /// search.json whose best paths are run again and written as demonstrations (no search)
  std::string replay;
  std::vector<std::vector<double>> warm;  ///< read from warm_start
};

// A point of an executed path in D's base frame, from the dressing start on.
struct PathPoint {
  double t_s;
  Eigen::Vector3d B_p;  ///< [m]
};

// One candidate's episode, as its child sends it back.
struct Candidate {
  double cost = 1e9;
  std::string label;
  double progress = 0.0;     ///< best ring progress [-]
  double path_length = 0.0;  ///< [m]
  double force = 0.0;        ///< peak cloth-on-arm force [N]
  double pull = 0.0;         ///< peak pull on the gripper [N]
  double seam_gap = 0.0;     ///< seam to the shoulder at the end [m]
  double from_elbow = 0.0;   ///< where the seam rests: + up the upper arm, - on the forearm [m]
  std::vector<PathPoint> path;
  ArmPosture posture;                                     ///< the static posture, D frame
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< D's TCP orientation at the end
};

// The best candidate of a posture's search and its parameters.
struct SearchResult {
  Candidate best;
  std::vector<double> best_x;
};

nlohmann::json toJson(const Candidate& c) {
  nlohmann::json path = nlohmann::json::array();
  for (const PathPoint& p : c.path)
    path.push_back({p.t_s, p.B_p.x(), p.B_p.y(), p.B_p.z()});
  const ArmPosture& P = c.posture;
  return {{"cost", c.cost},
          {"label", c.label},
          {"progress", c.progress},
          {"path_length", c.path_length},
          {"force", c.force},
          {"pull", c.pull},
          {"seam_gap", c.seam_gap},
          {"from_elbow", c.from_elbow},
          {"path", path},
          {"posture",
           {P.p_s.x(), P.p_s.y(), P.p_s.z(), P.p_e.x(), P.p_e.y(), P.p_e.z(), P.p_h.x(), P.p_h.y(),
            P.p_h.z()}},
          {"q", {c.q.x(), c.q.y(), c.q.z(), c.q.w()}}};
}

Candidate candidateFromJson(const nlohmann::json& j) {
  Candidate c;
  c.cost = j.at("cost").get<double>();
  c.label = j.at("label").get<std::string>();
  c.progress = j.at("progress").get<double>();
  c.path_length = j.at("path_length").get<double>();
  c.force = j.at("force").get<double>();
  c.pull = j.at("pull").get<double>();
  c.seam_gap = j.at("seam_gap").get<double>();
  c.from_elbow = j.at("from_elbow").get<double>();
  for (const auto& row : j.at("path")) {
    const std::vector<double> v = row.get<std::vector<double>>();
    c.path.push_back({v.at(0), Eigen::Vector3d(v.at(1), v.at(2), v.at(3))});
  }
  const std::vector<double> P = j.at("posture").get<std::vector<double>>();
  c.posture.p_s = Eigen::Vector3d(P.at(0), P.at(1), P.at(2));
  c.posture.p_e = Eigen::Vector3d(P.at(3), P.at(4), P.at(5));
  c.posture.p_h = Eigen::Vector3d(P.at(6), P.at(7), P.at(8));
  const std::vector<double> q = j.at("q").get<std::vector<double>>();
  c.q = Eigen::Quaterniond(q.at(3), q.at(0), q.at(1), q.at(2));
  return c;
}

// Cost: a success costs its path length plus 5 cm per newton of peak cloth-on-arm force and
// 2 cm per newton of peak pull (an expert does not haul on the shirt); a failure costs more
// than any success, less the further the ring got.
double cost(const EpisodeResult& r) {
  const EpisodeMetrics& m = r.metrics;
  if (r.outcome == Outcome::success)
    return m.path_length_m + 0.05 * m.peak_force_on_arm_N + 0.02 * m.peak_pull_N;
  return 10.0 + 10.0 * (1.0 - std::clamp(m.progress_max, 0.0, 1.0)) + m.path_length_m;
}

// The commanded path (the policy's targets) in D's base frame, from the dressing start on, every
// 20 ms. The demonstration is what the search's expert asked for: the gripper trails it by the
// impedance's deflection under the cloth's pull, and a policy trained on the trailing path would
// command it and trail it once more (the learned goal ended 7 % of the arm short).
std::vector<PathPoint> commandedPath(const EpisodeResult& r, const Eigen::Isometry3d& B_T_W) {
  double t_start = 0.0;
  for (const EpisodeEvent& e : r.events)
    if (e.type == "dressing_start")
      t_start = e.t;
  std::vector<PathPoint> path;
  double next = t_start;
  for (const EpisodeSample& s : r.samples) {
    if (s.t + 1e-9 < next)
      continue;
    next += 0.02;
    path.push_back({s.t - t_start, B_T_W * s.W_p_target});
  }
  return path;
}

// One candidate's episode (runs in a child).
std::string evaluate(const Scenario& base, double psi_deg, const std::vector<double>& x) {
  Scenario sc = base;
  sc.scene.elbow_angle = psi_deg * kDeg;
  sc.policy.type = PolicyType::knot_path;
  sc.policy.knots = knotPath(x);
  sc.policy.knot_params.s_target = endS(x);
  Episode ep(sc, makePolicy(sc));
  const EpisodeResult& r = ep.run();
  Candidate c;
  c.cost = cost(r);
  c.label = outcomeName(r.outcome);
  c.progress = r.metrics.progress_max;
  c.path_length = r.metrics.path_length_m;
  c.force = r.metrics.peak_force_on_arm_N;
  c.pull = r.metrics.peak_pull_N;
  c.seam_gap = r.metrics.seam_gap_final_m;
  c.from_elbow = r.samples.empty() ? 0.0 : r.samples.back().from_elbow_m;
  c.path = commandedPath(r, sc.scene.W_T_B_D.inverse());
  c.posture = ep.scene().initialPostureD();
  const Eigen::Map<const Eigen::Matrix4d> T(ep.scene().stateD().O_T_EE.data());
  c.q = Eigen::Quaterniond(T.block<3, 3>(0, 0));
  return toJson(c).dump();
}

// Range [lo, hi] of parameter d: delta_l, delta_theta alternating, then the end s.
std::pair<double, double> knotRange(std::size_t d) {
  if (d + 1 == kDim)
    return {kMinEndS, kMaxEndS};
  return d % 2 == 0 ? std::pair{kMinDeltaL, kMaxDeltaL}
                    : std::pair{-kMaxDeltaTheta, kMaxDeltaTheta};
}

double knotSpan(std::size_t d) {
  const auto [lo, hi] = knotRange(d);
  return hi - lo;
}

// The first candidates of the first iteration: the plain path along the arm to over the
// shoulder, that path turned a quarter and a half of the way round either side (an expert's
// first guesses), then the paths that succeeded at other postures (--warm-start; an expert
// tries at one posture what worked at another). The search takes it from there.
std::vector<std::vector<double>> seedCandidates(const std::vector<std::vector<double>>& warm) {
  std::vector<std::vector<double>> seeds;
  for (const double turn : {0.0, 0.785, -0.785, 1.571, -1.571}) {
    std::vector<double> x(kDim, 0.0);
    x.back() = 1.3;
    for (std::size_t i = 0; i + 1 < kDim; i += 2)
      x[i + 1] = turn;
    seeds.push_back(x);
  }
  seeds.insert(seeds.end(), warm.begin(), warm.end());
  return seeds;
}

// A search log (search.json) named by `option`; bad input is an InputError naming both.
nlohmann::json readSearchLog(const std::string& path, const std::string& option) {
  std::ifstream in(path);
  if (!in)
    throw InputError(option + ": cannot read " + path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(option + ": " + path + ": " + e.what());
  }
}

// The best parameters of every successful posture in a search log (search.json).
std::vector<std::vector<double>> warmStart(const std::string& path) {
  std::vector<std::vector<double>> out;
  if (path.empty())
    return out;
  for (const auto& entry : readSearchLog(path, "--warm-start")) {
    if (!entry.is_object() || entry.value("label", "") != "success" || !entry.contains("x"))
      continue;
    const std::vector<double> x = entry.at("x").get<std::vector<double>>();
    if (x.size() == kDim)
      out.push_back(x);
  }
  return out;
}

// The cross-entropy search's sampling distribution over the knot offsets.
struct SearchDistribution {
  std::vector<double> mean, sigma;
};

std::vector<std::vector<double>> sampleCandidates(std::mt19937_64& rng,
                                                  const SearchDistribution& dist, int population,
                                                  int iteration,
                                                  const std::vector<std::vector<double>>& seeds) {
  const std::size_t dim = dist.mean.size();
  std::vector<std::vector<double>> xs(static_cast<std::size_t>(population));
  for (int k = 0; k < population; ++k) {
    auto& x = xs[static_cast<std::size_t>(k)];
    x.resize(dim);
    const bool seeded = iteration == 0 && static_cast<std::size_t>(k) < seeds.size();
    const std::vector<double>& seed = seeded ? seeds[static_cast<std::size_t>(k)] : x;
    for (std::size_t d = 0; d < dim; ++d) {
      // draws are made for every candidate, so the seeds do not shift the others' draws
      const double v = std::normal_distribution<double>(dist.mean[d], dist.sigma[d])(rng);
      const auto [lo, hi] = knotRange(d);
      x[d] = std::clamp(seeded ? seed[d] : v, lo, hi);
    }
  }
  return xs;
}

// The elite's mean and spread (with a floor, so the search keeps exploring).
void refit(SearchDistribution& dist, const std::vector<std::vector<double>>& xs,
           std::vector<std::pair<double, int>> ranked, int elite) {
  std::sort(ranked.begin(), ranked.end());
  const int ne = std::min<int>(elite, static_cast<int>(ranked.size()));
  for (std::size_t d = 0; d < dist.mean.size() && ne > 0; ++d) {
    double m = 0.0;
    for (int e = 0; e < ne; ++e)
      m += xs[static_cast<std::size_t>(ranked[static_cast<std::size_t>(e)].second)][d] / ne;
    double v = 0.0;
    for (int e = 0; e < ne; ++e) {
      const double dx =
          xs[static_cast<std::size_t>(ranked[static_cast<std::size_t>(e)].second)][d] - m;
      v += dx * dx / ne;
    }
    dist.mean[d] = m;
    dist.sigma[d] = std::max(std::sqrt(v), 0.025 * knotSpan(d));
  }
}

SearchResult searchPosture(const DemosConfig& c, const Scenario& base, double psi) {
  std::mt19937_64 rng(c.seed * 1000003ULL + static_cast<std::uint64_t>(std::lround(psi * 100)));
  const std::size_t dim = kDim;
  SearchDistribution dist{std::vector<double>(dim, 0.0), std::vector<double>(dim)};
  for (std::size_t d = 0; d < dim; ++d) {
    const auto [lo, hi] = knotRange(d);
    dist.mean[d] = d + 1 == dim ? 0.5 * (lo + hi) : 0.0;
    dist.sigma[d] = 0.25 * knotSpan(d);
  }
  std::optional<SearchResult> best;
  for (int it = 0; it < c.iterations; ++it) {
    const std::vector<std::vector<double>> xs =
        sampleCandidates(rng, dist, c.population, it, seedCandidates(c.warm));
    const auto res = runInChildren(
        c.population, [&](int k) { return evaluate(base, psi, xs[static_cast<std::size_t>(k)]); },
        {c.jobs, 600.0, ""});
    std::vector<std::pair<double, int>> ranked;
    int successes = 0;
    for (int k = 0; k < c.population; ++k) {
      const auto& r = res[static_cast<std::size_t>(k)];
      if (!r)
        continue;
      const Candidate cand = candidateFromJson(nlohmann::json::parse(*r));
      ranked.push_back({cand.cost, k});
      successes += cand.label == "success" ? 1 : 0;
      if (!best || cand.cost < best->best.cost)
        best = SearchResult{cand, xs[static_cast<std::size_t>(k)]};
    }
    if (!best)
      throw std::runtime_error("psi " + std::to_string(psi) + " deg: every candidate crashed");
    refit(dist, xs, ranked, c.elite);
    std::printf(
        "psi %6.2f deg  iteration %d/%d (%d candidates): %d of %d succeeded; best cost %.3f (%s, "
        "ring %.3f, end s %.2f)\n",
        psi, it + 1, c.iterations, (it + 1) * c.population, successes, c.population,
        best->best.cost, best->best.label.c_str(), best->best.progress, endS(best->best_x));
    std::fflush(stdout);
  }
  return *best;
}

// The best path as a demonstration (in rejected/ when it did not succeed: no demonstration,
// kept aside, not trained on) and its search record in search/<name>.json.
void writeDemonstration(const DemosConfig& c, double psi, const SearchResult& s) {
  const Candidate& best = s.best;
  Demonstration demo;
  char name[64];
  std::snprintf(name, sizeof name, "psi%06.2f", psi);
  demo.name = name;
  demo.posture = best.posture;
  for (const PathPoint& p : best.path) {
    demo.t.push_back(p.t_s);
    demo.x.push_back(p.B_p);
    demo.q.push_back(best.q);
  }
  const std::filesystem::path out(c.out);
  const bool ok = best.label == "success";
  const std::filesystem::path folder = ok ? out : out / "rejected";
  std::filesystem::create_directories(folder);
  std::error_code ec;
  std::filesystem::remove(out / (demo.name + ".csv"), ec);
  std::filesystem::remove(out / "rejected" / (demo.name + ".csv"), ec);
  const std::string file = (folder / (demo.name + ".csv")).string();
  writeDemonstrationCsv(file, demo);
  const nlohmann::json entry = {{"psi_deg", psi},
                                {"file", std::filesystem::relative(file, c.out).string()},
                                {"label", best.label},
                                {"cost", best.cost},
                                {"ring_progress", best.progress},
                                {"path_length_m", best.path_length},
                                {"peak_force_on_arm_N", best.force},
                                {"peak_pull_N", best.pull},
                                {"seam_gap_m", best.seam_gap},
                                {"seam_from_elbow_m", best.from_elbow},
                                {"knots_s", kKnotS},
                                {"end_s", endS(s.best_x)},
                                {"x", s.best_x},
                                {"seed", c.seed},
                                {"iterations", c.iterations},
                                {"population", c.population}};
  std::filesystem::create_directories(out / "search");
  writeFileAtomic((out / "search" / (demo.name + ".json")).string(), entry.dump(2) + "\n");
  std::printf("psi %6.2f deg -> %s: %s, path %.3f m, force %.2f N\n", psi, file.c_str(),
              best.label.c_str(), best.path_length, best.force);
}

// search.json: every posture searched so far (reruns of some postures merge in).
void writeSearchLog(const std::string& out) {
  std::vector<std::filesystem::path> parts;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out) / "search"))
    if (e.path().extension() == ".json")
      parts.push_back(e.path());
  std::sort(parts.begin(), parts.end());
  nlohmann::json log = nlohmann::json::array();
  for (const auto& p : parts) {
    std::ifstream f(p);
    log.push_back(nlohmann::json::parse(f));
  }
  writeFileAtomic((std::filesystem::path(out) / "search.json").string(), log.dump(2) + "\n");
}

// --replay: each posture's best path of an earlier search, run again (deterministic: the same
// episode) and written as its demonstration; the search record keeps that search's budget.
void replaySearch(const DemosConfig& c, const Scenario& base) {
  const nlohmann::json log = readSearchLog(c.replay, "--replay");
  struct Entry {
    double psi;
    std::vector<double> x;
    int iterations, population;
  };
  std::vector<Entry> entries;
  for (const auto& e : log) {
    if (!e.is_object() || !e.contains("x") || !e.contains("psi_deg"))
      throw InputError("--replay: " + c.replay + ": every entry needs psi_deg and x");
    Entry en{e.at("psi_deg").get<double>(), e.at("x").get<std::vector<double>>(),
             e.value("iterations", c.iterations), e.value("population", c.population)};
    if (en.x.size() != kDim)
      throw InputError("--replay: " + c.replay + ": psi " + std::to_string(en.psi) + ": x has " +
                       std::to_string(en.x.size()) + " values, this path family " +
                       std::to_string(kDim));
    entries.push_back(en);
  }
  const auto res = runInChildren(static_cast<int>(entries.size()),
                                 [&](int k) {
                                   const Entry& en = entries[static_cast<std::size_t>(k)];
                                   return evaluate(base, en.psi, en.x);
                                 },
                                 {c.jobs, 600.0, ""});
  for (std::size_t k = 0; k < entries.size(); ++k) {
    if (!res[k])
      throw std::runtime_error("psi " + std::to_string(entries[k].psi) + ": the replay crashed");
    DemosConfig ck = c;
    ck.iterations = entries[k].iterations;
    ck.population = entries[k].population;
    writeDemonstration(ck, entries[k].psi,
                       {candidateFromJson(nlohmann::json::parse(*res[k])), entries[k].x});
  }
}

void addOptions(CLI::App& app, DemosConfig& c) {
  app.add_option("--scenario", c.scenario_path, "base scenario (static arm, no stretch)")
      ->required();
  app.add_option("--out", c.out, "demonstration folder")->capture_default_str();
  app.add_option("--postures", c.postures, "elbow angles [deg]")->delimiter(',');
  app.add_option("--iterations", c.iterations, "cross-entropy iterations")
      ->check(CLI::Range(1, 50));
  app.add_option("--population", c.population, "candidates per iteration")
      ->check(CLI::Range(2, 200));
  app.add_option("--elite", c.elite, "elite candidates per iteration")->check(CLI::Range(1, 100));
  app.add_option("--seed", c.seed, "search seed")->capture_default_str();
  app.add_option("--jobs", c.jobs, "episodes side by side (0: all cores)");
  app.add_option("--replay", c.replay,
                 "search.json of an earlier search: run each posture's best path again and "
                 "write it as the demonstration, without searching");
  app.add_option("--warm-start", c.warm_start,
                 "search.json of an earlier search: its successful paths are tried first");
}

int run(const DemosConfig& config) {
  DemosConfig c = config;
  c.warm = warmStart(c.warm_start);
  Scenario base;
  try {
    base = loadScenario(c.scenario_path);
  } catch (const ScenarioError& e) {
    throw InputError(e.what());
  }
  if (c.elite > c.population)
    throw InputError("--elite must not exceed --population");
  std::filesystem::create_directories(c.out);
  if (!c.replay.empty()) {
    replaySearch(c, base);
  } else {
    for (const double psi : c.postures)
      writeDemonstration(c, psi, searchPosture(c, base, psi));
  }
  writeSearchLog(c.out);
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Training demonstrations found by a path search in the twin", "armscye-demos");
  DemosConfig c;
  addOptions(app, c);
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
