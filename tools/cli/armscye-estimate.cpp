// armscye-estimate: fit the estimator's Q from a stretch, or run the estimator on a stretch.
//   armscye-estimate --train STRETCH.csv                  fit Q (17)-(19) and print it
//   armscye-estimate --test STRETCH.csv [--out EST.csv]    estimate the elbow from the hand column
// With both, Q fitted on --train is used for --test; otherwise --q (default: the paper's (19)).
#include <cstdio>
#include <string>
#include <vector>

#include "controllers/posture_estimator.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/posture_csv.hpp"

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  using namespace armscye;
  CLI::App app("Vision-free posture estimation from the hand position alone", "armscye-estimate");
  std::string train, test, out;
  std::vector<double> q_diag;
  bool paper = false;
  app.add_option("--train", train, "posture CSV of a stretch to fit Q from")
      ->check(CLI::ExistingFile);
  app.add_option("--test", test, "posture CSV to run the estimator on")->check(CLI::ExistingFile);
  app.add_option("--out", out, "write the estimated elbow per row (needs --test)");
  addListOption(app, "--q", q_diag, "diagonal of Q (4 values, comma- or space-separated)", 4);
  app.add_flag("--paper-recursion", paper,
               "use dp = p_h(T) - p_h(T-1) as in (10) instead of feedback on the estimate");
  return runCli(app, argc, argv, [&]() -> int {
    if (train.empty() && test.empty()) {
      throw InputError("give --train STRETCH.csv and/or --test STRETCH.csv");
    }
    EstimatorConfig cfg;
    cfg.feedback = !paper;
    if (q_diag.size() == 4) {
      cfg.Q_diag = Eigen::Vector4d(q_diag[0], q_diag[1], q_diag[2], q_diag[3]);
      if (!(cfg.Q_diag.array() > 0.0).all() || !cfg.Q_diag.allFinite()) {
        throw InputError("--q: expected four positive finite numbers");
      }
    }
    if (!train.empty()) {
      const PostureSequence seq = readPostureCsv(train);
      if (seq.postures.size() < 2) {
        throw InputError(train + ": need at least two rows to fit Q");
      }
      const ArmModel model = makeArmModel(seq.postures.front());
      cfg.Q_diag = fitQ(anglesOf(model, seq.postures));
      std::printf("Q = diag(%.2f, %.2f, %.2f, %.2f)\n", cfg.Q_diag[0], cfg.Q_diag[1], cfg.Q_diag[2],
                  cfg.Q_diag[3]);
    }
    if (!test.empty()) {
      const PostureSequence seq = readPostureCsv(test);
      const ArmModel model = makeArmModel(seq.postures.front());
      EstimatorState est = initEstimator(model, seq.postures.front());
      double e_max = 0.0, e_sum = 0.0;
      std::vector<std::vector<double>> rows;
      for (std::size_t i = 0; i < seq.postures.size(); ++i) {
        if (i > 0) {
          estimateStep(model, cfg, est, seq.postures[i].p_h);  // the hand column only
        }
        const double e = (est.posture.p_e - seq.postures[i].p_e).norm();
        e_max = std::max(e_max, e);
        e_sum += e;
        rows.push_back(
            {seq.t[i], est.posture.p_e.x(), est.posture.p_e.y(), est.posture.p_e.z(), e * 1e3});
      }
      if (!out.empty()) {
        writeCsvAtomic(out, {"t", "elbow_x", "elbow_y", "elbow_z", "error_mm"}, rows);
      }
      std::printf("error_max_mm %.2f\nerror_avg_mm %.2f\n", e_max * 1e3,
                  e_sum / static_cast<double>(seq.postures.size()) * 1e3);
    }
    return 0;
  });
}
