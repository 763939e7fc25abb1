// armscye-demos: training demonstrations found *in the twin*.
// For each static training posture (the paper's mannequin elbow angles, Fig. 12) a cross-entropy
// search over a low-dimensional family of dressing paths — knots of (delta_l, delta_theta) in
// the dressing coordinate at three progress values — looks for a successful path of low
// length and low cloth-on-arm force. Nothing about inner or outer strategies is coded in:
// whichever the search finds is what the physics of this twin rewards. Each candidate is one
// full episode (static arm, no stretch) run in its own child process, two at a time by
// default. The best path's executed gripper poses are written as a demonstration CSV in the
// dressing robot's base frame, with the static posture, exactly as a kinesthetic recording; a
// posture where no candidate succeeded gets its best try in rejected/ (not trained on).
// OUT/search/<name>.json records each posture's search; OUT/search.json collects them all, so
// a rerun of some postures (e.g. with a larger population) merges in.
//
//   armscye-demos --scenario assets/scenarios/demo_search.yaml --out assets/demos
//                 [--postures 80.48,81.65,...] [--iterations 4] [--population 8] [--elite 3]
//                 [--seed 1] [--jobs 2]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

// The path family: offsets at three progress knots, held from the last knot to the shoulder.
const std::vector<double> kKnotS = {0.3, 0.55, 0.8};
constexpr double kMaxDeltaL = 0.06;        // [m]
constexpr double kMaxDeltaTheta = 1.5708;  // [rad]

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

struct Evaluation {
  double cost = 1e9;
  std::string label;
  double progress = 0.0;
  double path_length = 0.0;
  double force = 0.0;
  Demonstration demo;
};

// Cost: a success costs its path length plus 5 cm per newton of peak cloth-on-arm force; a
// failure costs more than any success, less the further the ring got.
double cost(const EpisodeResult& r) {
  const EpisodeMetrics& m = r.metrics;
  if (r.outcome == Outcome::success)
    return m.path_length_m + 0.05 * m.peak_force_on_arm_N;
  return 10.0 + 10.0 * (1.0 - std::clamp(m.progress_max, 0.0, 1.0)) + m.path_length_m;
}

std::string evaluate(const Scenario& base, double psi_deg, const std::vector<double>& x) {
  Scenario sc = base;
  sc.scene.elbow_angle = psi_deg * kDeg;
  sc.policy.type = PolicyType::knot_path;
  sc.policy.knots = knotPath(x);
  Episode ep(sc, makePolicy(sc));
  const EpisodeResult& r = ep.run();
  nlohmann::json j;
  j["cost"] = cost(r);
  j["label"] = outcomeName(r.outcome);
  j["progress"] = r.metrics.progress_max;
  j["path_length"] = r.metrics.path_length_m;
  j["force"] = r.metrics.peak_force_on_arm_N;
  // the executed path in D's base frame, from the dressing start on, every 20 ms
  const Eigen::Isometry3d B_T_W = sc.scene.W_T_B_D.inverse();
  double t_start = 0.0;
  for (const EpisodeEvent& e : r.events)
    if (e.type == "dressing_start")
      t_start = e.t;
  nlohmann::json path = nlohmann::json::array();
  double next = t_start;
  for (const EpisodeSample& s : r.samples) {
    if (s.t + 1e-9 < next)
      continue;
    next += 0.02;
    const Eigen::Vector3d p = B_T_W * s.W_p_gripper;
    path.push_back({s.t - t_start, p.x(), p.y(), p.z()});
  }
  j["path"] = path;
  const ArmPosture P = ep.scene().initialPostureD();
  j["posture"] = {P.p_s.x(), P.p_s.y(), P.p_s.z(), P.p_e.x(), P.p_e.y(),
                  P.p_e.z(), P.p_h.x(), P.p_h.y(), P.p_h.z()};
  const Eigen::Map<const Eigen::Matrix4d> T(ep.scene().stateD().O_T_EE.data());
  const Eigen::Quaterniond q(T.block<3, 3>(0, 0));
  j["q"] = {q.x(), q.y(), q.z(), q.w()};
  return j.dump();
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Training demonstrations found by a path search in the twin", "armscye-demos");
  std::string scenario_path;
  std::string out = "assets/demos";
  std::vector<double> postures = {80.48, 81.65, 87.49, 106.07, 131.13, 143.47, 149.3, 160.98};
  int iterations = 4;
  int population = 8;
  int elite = 3;
  std::uint64_t seed = 1;
  int jobs = 0;
  app.add_option("--scenario", scenario_path, "base scenario (static arm, no stretch)")->required();
  app.add_option("--out", out, "demonstration folder")->capture_default_str();
  app.add_option("--postures", postures, "elbow angles [deg]")->delimiter(',');
  app.add_option("--iterations", iterations, "cross-entropy iterations")->check(CLI::Range(1, 50));
  app.add_option("--population", population, "candidates per iteration")->check(CLI::Range(2, 200));
  app.add_option("--elite", elite, "elite candidates per iteration")->check(CLI::Range(1, 100));
  app.add_option("--seed", seed, "search seed")->capture_default_str();
  app.add_option("--jobs", jobs, "episodes side by side (0: all cores)");
  return runCli(app, argc, argv, [&]() -> int {
    Scenario base;
    try {
      base = loadScenario(scenario_path);
    } catch (const ScenarioError& e) {
      throw InputError(e.what());
    }
    if (elite > population)
      throw InputError("--elite must not exceed --population");
    std::filesystem::create_directories(out);
    nlohmann::json log = nlohmann::json::array();
    for (const double psi : postures) {
      std::mt19937_64 rng(seed * 1000003ULL + static_cast<std::uint64_t>(std::lround(psi * 100)));
      const std::size_t dim = 2 * kKnotS.size();
      std::vector<double> mean(dim, 0.0);
      std::vector<double> sigma(dim);
      for (std::size_t d = 0; d < dim; ++d)
        sigma[d] = 0.5 * (d % 2 == 0 ? kMaxDeltaL : kMaxDeltaTheta);
      nlohmann::json best;
      std::vector<double> best_x;
      for (int it = 0; it < iterations; ++it) {
        std::vector<std::vector<double>> xs(static_cast<std::size_t>(population));
        for (int k = 0; k < population; ++k) {
          auto& x = xs[static_cast<std::size_t>(k)];
          x.resize(dim);
          for (std::size_t d = 0; d < dim; ++d) {
            const double lim = d % 2 == 0 ? kMaxDeltaL : kMaxDeltaTheta;
            // the first candidate of the first iteration is the plain path along the arm
            const double v = (it == 0 && k == 0)
                                 ? 0.0
                                 : std::normal_distribution<double>(mean[d], sigma[d])(rng);
            x[d] = std::clamp(v, -lim, lim);
          }
        }
        const auto res = runInChildren(
            population, [&](int k) { return evaluate(base, psi, xs[static_cast<std::size_t>(k)]); },
            {jobs, 600.0, ""});
        std::vector<std::pair<double, int>> ranked;
        for (int k = 0; k < population; ++k) {
          const auto& r = res[static_cast<std::size_t>(k)];
          if (!r)
            continue;
          const nlohmann::json j = nlohmann::json::parse(*r);
          ranked.push_back({j["cost"].get<double>(), k});
          if (best.is_null() || j["cost"].get<double>() < best["cost"].get<double>()) {
            best = j;
            best_x = xs[static_cast<std::size_t>(k)];
          }
        }
        std::sort(ranked.begin(), ranked.end());
        const int ne = std::min<int>(elite, static_cast<int>(ranked.size()));
        for (std::size_t d = 0; d < dim && ne > 0; ++d) {
          double m = 0.0;
          for (int e = 0; e < ne; ++e)
            m += xs[static_cast<std::size_t>(ranked[static_cast<std::size_t>(e)].second)][d] / ne;
          double v = 0.0;
          for (int e = 0; e < ne; ++e) {
            const double dx =
                xs[static_cast<std::size_t>(ranked[static_cast<std::size_t>(e)].second)][d] - m;
            v += dx * dx / ne;
          }
          const double floor = 0.05 * (d % 2 == 0 ? kMaxDeltaL : kMaxDeltaTheta);
          mean[d] = m;
          sigma[d] = std::max(std::sqrt(v), floor);
        }
        std::printf("psi %6.2f deg  iteration %d: best cost %.3f (%s, ring %.3f)\n", psi, it + 1,
                    best["cost"].get<double>(), best["label"].get<std::string>().c_str(),
                    best["progress"].get<double>());
        std::fflush(stdout);
      }
      // the best path as a demonstration
      Demonstration demo;
      char name[64];
      std::snprintf(name, sizeof name, "psi%06.2f", psi);
      demo.name = name;
      const std::vector<double> P = best["posture"].get<std::vector<double>>();
      demo.posture.p_s = Eigen::Vector3d(P[0], P[1], P[2]);
      demo.posture.p_e = Eigen::Vector3d(P[3], P[4], P[5]);
      demo.posture.p_h = Eigen::Vector3d(P[6], P[7], P[8]);
      const Eigen::Quaterniond q(best["q"][3].get<double>(), best["q"][0].get<double>(),
                                 best["q"][1].get<double>(), best["q"][2].get<double>());
      for (const auto& row : best["path"]) {
        const std::vector<double> v = row.get<std::vector<double>>();
        demo.t.push_back(v[0]);
        demo.x.emplace_back(v[1], v[2], v[3]);
        demo.q.push_back(q);
      }
      // a path that did not succeed is no demonstration: it is kept aside, not trained on
      const bool ok = best["label"].get<std::string>() == "success";
      const std::filesystem::path folder =
          ok ? std::filesystem::path(out) : std::filesystem::path(out) / "rejected";
      std::filesystem::create_directories(folder);
      std::error_code ec;
      std::filesystem::remove(std::filesystem::path(out) / (demo.name + ".csv"), ec);
      std::filesystem::remove(std::filesystem::path(out) / "rejected" / (demo.name + ".csv"), ec);
      const std::string file = (folder / (demo.name + ".csv")).string();
      writeDemonstrationCsv(file, demo);
      nlohmann::json entry = {{"psi_deg", psi},
                              {"file", std::filesystem::relative(file, out).string()},
                              {"label", best["label"]},
                              {"cost", best["cost"]},
                              {"ring_progress", best["progress"]},
                              {"path_length_m", best["path_length"]},
                              {"peak_force_on_arm_N", best["force"]},
                              {"knots_s", kKnotS},
                              {"x", best_x},
                              {"seed", seed},
                              {"iterations", iterations},
                              {"population", population}};
      std::filesystem::create_directories(std::filesystem::path(out) / "search");
      writeFileAtomic((std::filesystem::path(out) / "search" / (demo.name + ".json")).string(),
                      entry.dump(2) + "\n");
      std::printf("psi %6.2f deg -> %s: %s, path %.3f m, force %.2f N\n", psi, file.c_str(),
                  best["label"].get<std::string>().c_str(), best["path_length"].get<double>(),
                  best["force"].get<double>());
    }
    // search.json: every posture searched so far (reruns of some postures merge in)
    std::vector<std::filesystem::path> parts;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out) / "search"))
      if (e.path().extension() == ".json")
        parts.push_back(e.path());
    std::sort(parts.begin(), parts.end());
    for (const auto& p : parts) {
      std::ifstream f(p);
      log.push_back(nlohmann::json::parse(f));
    }
    writeFileAtomic((std::filesystem::path(out) / "search.json").string(), log.dump(2) + "\n");
    return 0;
  });
}
