// armscye-train: learn a dressing policy from a directory of demonstration CSV files.
//   armscye-train --demos DIR --policy dressing-coordinate|tpgmm --out POLICY.json
//                 [--k-min 1] [--k-max 10] [--seed 0] [--v-hint 0,0,1] [--no-dz]
//                 [--report REPORT.txt]
// Prints (and writes next to the policy, POLICY.json.report.txt by default) a short report:
// K chosen by BIC, log-likelihood, per-demonstration reconstruction error. Bad input: status 2.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <sstream>
#include "engine/io/cli_support.hpp"

#include "controllers/dressing_policy.hpp"
#include "controllers/tpgmm_policy.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/demonstration_csv.hpp"
#include "engine/io/model_json.hpp"

namespace {

using namespace armscye;

void bicLines(std::ostringstream& r, const std::string& what, const std::vector<int>& k,
              const std::vector<double>& bic, const std::vector<double>& ll, int best, int n) {
  r << what << ": K chosen by BIC = " << k[static_cast<std::size_t>(best)]
    << ", log-likelihood = " << ll[static_cast<std::size_t>(best)] << " ("
    << ll[static_cast<std::size_t>(best)] / n << " per sample)\n  BIC per K:";
  for (std::size_t i = 0; i < k.size(); ++i)
    r << " " << k[i] << ":" << bic[i];
  r << "\n";
}

void errorLines(std::ostringstream& r, const std::vector<ReconstructionError>& errors) {
  r << "reconstruction error per demonstration [mm] (rms, max):\n";
  for (const ReconstructionError& e : errors) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-32s %8.2f %8.2f\n", e.name.c_str(), 1e3 * e.rms,
                  1e3 * e.max);
    r << line;
  }
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Train a dressing policy from demonstration CSV files."};
  std::string demos_dir, policy, out, report_path;
  int k_min = 1, k_max = 10;
  std::uint64_t seed = 0;
  std::vector<double> v_hint = {0.0, 0.0, 1.0};
  bool no_dz = false;
  app.add_option("--demos", demos_dir, "directory of demonstration *.csv files")->required();
  app.add_option("--policy", policy, "policy type")
      ->required()
      ->check(CLI::IsMember({"dressing-coordinate", "tpgmm"}));
  app.add_option("--out", out, "policy JSON")->required();
  app.add_option("--k-min", k_min, "smallest K tried by BIC")->check(CLI::PositiveNumber);
  app.add_option("--k-max", k_max, "largest K tried by BIC")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "k-means++ seed");
  app.add_option("--v-hint", v_hint, "direction towards the body (x,y,z)")
      ->expected(3)
      ->delimiter(',');
  app.add_flag("--no-dz", no_dz, "do not learn the gripper z-rotation (hold the orientation)");
  app.add_option("--report", report_path, "text report (default: OUT.report.txt)");
  if (const int rc = armscye::parseCli(app, argc, argv); rc >= 0) {
    return rc;
  }
  if (report_path.empty())
    report_path = out + ".report.txt";
  try {
    const std::vector<Demonstration> demos = readDemonstrationDir(demos_dir);
    const Eigen::Vector3d hint(v_hint[0], v_hint[1], v_hint[2]);
    std::size_t n = 0;
    for (const Demonstration& d : demos)
      n += d.t.size();
    std::ostringstream r;
    r << "armscye-train: " << demos.size() << " demonstrations, " << n << " samples, policy "
      << policy << "\n";
    if (policy == "dressing-coordinate") {
      DressingTrainingConfig c;
      c.k_min = k_min;
      c.k_max = k_max;
      c.fit.seed = seed;
      c.fit_dz = !no_dz;
      c.params.v_hint = hint;
      const DressingTrainingResult t = trainDressingCoordinatePolicy(demos, c);
      const int ni = static_cast<int>(n);
      bicLines(r, "delta_l", t.delta_l.k, t.delta_l.bic, t.delta_l.log_likelihood,
               t.delta_l.best_index, ni);
      bicLines(r, "delta_theta", t.delta_theta.k, t.delta_theta.bic, t.delta_theta.log_likelihood,
               t.delta_theta.best_index, ni);
      if (c.fit_dz)
        bicLines(r, "dz", t.dz.k, t.dz.bic, t.dz.log_likelihood, t.dz.best_index, ni);
      errorLines(r, t.errors);
      writePolicyJson(out, t.model);
    } else {
      TpGmmTrainingConfig c;
      c.k_min = k_min;
      c.k_max = k_max;
      c.fit.seed = seed;
      c.v_hint = hint;
      const TpGmmTrainingResult t = trainTpGmmPolicy(demos, c);
      const TpGmmBicSelection& s = t.selection;
      bicLines(r, "tpgmm", s.k, s.bic, s.log_likelihood, s.best_index, static_cast<int>(n));
      r << "duration = " << t.model.params.duration << " s\n";
      errorLines(r, t.errors);
      writePolicyJson(out, t.model);
    }
    std::cout << r.str();
    writeFileAtomic(report_path, r.str());
    return 0;
  } catch (const InputError& e) {
    std::cerr << "armscye-train: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "armscye-train: " << e.what() << "\n";
    return 2;
  }
}
