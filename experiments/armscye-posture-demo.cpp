// armscye-posture-demo: the vision-free posture estimator on synthetic stretches.
// A stretch is synthesised from each starting posture by a joint-stiffness arm that is *not*
// the estimator's rule (engine/sim/synthetic_stretch.hpp); Q is fitted on a separate training
// stretch, and the estimated elbow is compared with the ground truth (Table II's metric).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/posture_estimator.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/posture_csv.hpp"
#include "engine/sim/synthetic_stretch.hpp"

namespace {

armscye::ArmPosture startPosture(double psi_deg, double elevation_deg) {
  // Shoulder at the origin, x forward, z up; upper arm raised forward, forearm bent inwards.
  const double e = elevation_deg * M_PI / 180.0;
  armscye::ArmPosture p;
  p.p_e = 0.253 * Eigen::Vector3d(std::cos(e), 0.0, std::sin(e));
  const Eigen::Vector3d u = p.p_e.normalized();
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(u).normalized();  // inwards
  const double bend = M_PI - psi_deg * M_PI / 180.0;
  p.p_h = p.p_e + 0.264 * (std::cos(bend) * u + std::sin(bend) * side);
  return p;
}

struct PostureDemoConfig {
  std::string out = "out/posture-demo";  ///< output folder
  std::uint64_t seed = 1;                ///< tremor seed (case k: seed + k)
};

// Elbow error of an estimator run over a stretch [m].
struct ErrorStats {
  double max_m = 0.0, avg_m = 0.0;
};

struct CaseResult {
  std::string name;
  double psi_start_deg = 0.0, psi_end_deg = 0.0;
  ErrorStats fitted, paper;  ///< with the fitted Q, with the paper's Q
};

// The estimator on a stretch's hands; `rows` (when given) gets the elbow track for the CSV.
ErrorStats estimate(const armscye::SyntheticStretch& s, const armscye::EstimatorConfig& ec,
                    std::vector<std::vector<double>>* rows) {
  using namespace armscye;
  const ArmModel model = makeArmModel(s.postures.front());
  EstimatorState est = initEstimator(model, s.postures.front());
  ErrorStats err;
  for (std::size_t i = 0; i < s.postures.size(); ++i) {
    if (i > 0) {
      estimateStep(model, ec, est, s.postures[i].p_h);
    }
    const double e = (est.posture.p_e - s.postures[i].p_e).norm();
    err.max_m = std::max(err.max_m, e);
    err.avg_m += e / static_cast<double>(s.postures.size());
    if (rows) {
      const auto& g = s.postures[i].p_e;
      rows->push_back({s.t[i], g.x(), g.y(), g.z(), est.posture.p_e.x(), est.posture.p_e.y(),
                       est.posture.p_e.z(), e * 1e3});
    }
  }
  return err;
}

CaseResult runCase(const PostureDemoConfig& c, const armscye::SyntheticStretchConfig& cfg,
                   const armscye::EstimatorConfig& fitted, int idx, double psi0, double elev) {
  using namespace armscye;
  SyntheticStretchConfig sc = cfg;
  sc.seed = c.seed + static_cast<std::uint64_t>(idx);
  const SyntheticStretch s = synthesizeStretch(startPosture(psi0, elev), sc);
  EstimatorConfig paper = fitted;
  paper.Q_diag = EstimatorConfig{}.Q_diag;
  CaseResult r;
  r.name = "case" + std::to_string(idx);
  r.psi_start_deg = psi0;
  std::vector<std::vector<double>> rows;
  r.fitted = estimate(s, fitted, &rows);
  r.paper = estimate(s, paper, nullptr);
  writeCsvAtomic(c.out + "/" + r.name + ".csv",
                 {"t", "true_elbow_x", "true_elbow_y", "true_elbow_z", "est_elbow_x", "est_elbow_y",
                  "est_elbow_z", "error_mm"},
                 rows);
  r.psi_end_deg = elbowAngle(s.postures.back()) * 180.0 / M_PI;
  return r;
}

nlohmann::json caseJson(const CaseResult& r) {
  return {{"name", r.name},
          {"psi_start_deg", r.psi_start_deg},
          {"psi_end_deg", r.psi_end_deg},
          {"error_max_mm", r.fitted.max_m * 1e3},
          {"error_avg_mm", r.fitted.avg_m * 1e3},
          {"paper_Q_error_max_mm", r.paper.max_m * 1e3},
          {"paper_Q_error_avg_mm", r.paper.avg_m * 1e3}};
}

int run(const PostureDemoConfig& c) {
  using namespace armscye;
  SyntheticStretchConfig cfg;
  cfg.seed = c.seed;
  // Q from a training stretch
  const SyntheticStretch train = synthesizeStretch(startPosture(95.0, 10.0), cfg);
  const ArmModel train_model = makeArmModel(train.postures.front());
  EstimatorConfig est_cfg;
  est_cfg.Q_diag = fitQ(anglesOf(train_model, train.postures));
  std::printf("Q fitted on the training stretch = diag(%.2f, %.2f, %.2f, %.2f)\n",
              est_cfg.Q_diag[0], est_cfg.Q_diag[1], est_cfg.Q_diag[2], est_cfg.Q_diag[3]);
  std::printf("%-8s %8s %8s %14s %14s %14s %14s\n", "case", "psi0", "psi_end", "err_max_mm",
              "err_avg_mm", "paperQ_max_mm", "paperQ_avg_mm");
  nlohmann::json results;
  results["Q_fitted"] = {est_cfg.Q_diag[0], est_cfg.Q_diag[1], est_cfg.Q_diag[2],
                         est_cfg.Q_diag[3]};
  const std::vector<std::pair<double, double>> cases = {
      {80.0, 0.0}, {90.0, 20.0}, {105.0, -10.0}, {120.0, 15.0}, {70.0, 5.0}};
  int idx = 0;
  for (const auto& [psi0, elev] : cases) {
    const CaseResult r = runCase(c, cfg, est_cfg, ++idx, psi0, elev);
    std::printf("%-8s %8.1f %8.1f %14.1f %14.1f %14.1f %14.1f\n", r.name.c_str(), psi0,
                r.psi_end_deg, r.fitted.max_m * 1e3, r.fitted.avg_m * 1e3, r.paper.max_m * 1e3,
                r.paper.avg_m * 1e3);
    results["cases"].push_back(caseJson(r));
  }
  results["paper_table_II"] = {{"error_max_mm", {28, 26, 32, 28}},
                               {"error_avg_mm", {17, 14, 23, 15}}};
  writeFileAtomic(c.out + "/results.json", results.dump(2) + "\n");
  std::printf("wrote %s/results.json and case*.csv\n", c.out.c_str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace armscye;
  CLI::App app("Posture estimation on synthetic stretches", "armscye-posture-demo");
  PostureDemoConfig c;
  app.add_option("--out", c.out, "output folder")->capture_default_str();
  app.add_option("--seed", c.seed, "tremor seed")->capture_default_str();
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
