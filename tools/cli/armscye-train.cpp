// armscye-train: learn a dressing policy from a directory of demonstration CSV files.
//   armscye-train --demos DIR --policy dressing-coordinate|tpgmm --out POLICY.json
//                 [--k-min 1] [--k-max 10] [--k-limit 20] [--seed 0] [--v-hint 0,0,1]
//                 [--no-dz] [--report REPORT.txt]
// Prints (and writes next to the policy, POLICY.json.report.txt by default) a short report:
// K chosen by BIC, log-likelihood, per-demonstration reconstruction error. When BIC still falls
// at --k-max the search widens up to --k-limit; a choice still on the edge is reported as a
// warning (in the report and on stderr). Bad input: status 2.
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

// The BIC lines of one selection (a BicSelection or a TpGmmBicSelection), with the search-edge
// note: widened past k_max, or still on the edge (a warning, also on stderr).
template <class Selection>
void bicLines(std::ostringstream& r, const std::string& what, const Selection& sel, int n) {
  const std::vector<int>& k = sel.k;
  const auto best = static_cast<std::size_t>(sel.best_index);
  r << what << ": K chosen by BIC = " << k[best]
    << ", log-likelihood = " << sel.log_likelihood[best] << " (" << sel.log_likelihood[best] / n
    << " per sample)\n  BIC per K:";
  for (std::size_t i = 0; i < k.size(); ++i)
    r << " " << k[i] << ":" << sel.bic[i];
  r << "\n";
  if (sel.widened)
    r << "  BIC was still falling at --k-max " << sel.k_max_requested
      << ": the search was widened to K = " << k.back() << "\n";
  if (sel.at_upper_edge) {
    const std::string warning =
        what + ": BIC is lowest at the search edge K = " + std::to_string(k[best]) +
        " and still falling; the optimum lies beyond the search, so "
        "this K is not a BIC minimum (raise --k-limit, or give fewer, "
        "smoother components a larger regularisation)";
    r << "  WARNING: " << warning << "\n";
    printCliWarning("armscye-train", warning);
  }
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

// Trains the policy, writes it and the report; returns the exit status.
int train(const std::string& demos_dir, const std::string& policy, const std::string& out,
          const std::string& report_path, int k_min, int k_max, int k_limit, std::uint64_t seed,
          const std::vector<double>& v_hint, bool no_dz) {
  const std::vector<Demonstration> demos = readDemonstrationDir(demos_dir);
  const Eigen::Vector3d hint(v_hint[0], v_hint[1], v_hint[2]);
  std::size_t n = 0;
  for (const Demonstration& d : demos)
    n += d.t.size();
  std::ostringstream r;
  r << "armscye-train: " << demos.size() << " demonstrations, " << n << " samples, policy "
    << policy << "\n";
  const int ni = static_cast<int>(n);
  if (policy == "dressing-coordinate") {
    DressingTrainingConfig c;
    c.k_min = k_min;
    c.k_max = k_max;
    c.k_limit = k_limit;
    c.fit.seed = seed;
    c.fit_dz = !no_dz;
    c.params.v_hint = hint;
    const DressingTrainingResult t = trainDressingCoordinatePolicy(demos, c);
    bicLines(r, "delta_l", t.delta_l, ni);
    bicLines(r, "delta_theta", t.delta_theta, ni);
    if (c.fit_dz)
      bicLines(r, "dz", t.dz, ni);
    r << "s_target = " << t.model.params.s_target
      << " (the largest of the demonstrations' final progress)\n";
    errorLines(r, t.errors);
    writePolicyJson(out, t.model);
  } else {
    TpGmmTrainingConfig c;
    c.k_min = k_min;
    c.k_max = k_max;
    c.k_limit = k_limit;
    c.fit.seed = seed;
    c.v_hint = hint;
    const TpGmmTrainingResult t = trainTpGmmPolicy(demos, c);
    bicLines(r, "tpgmm", t.selection, ni);
    r << "duration = " << t.model.params.duration << " s\n";
    errorLines(r, t.errors);
    writePolicyJson(out, t.model);
  }
  std::cout << r.str();
  writeFileAtomic(report_path, r.str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Train a dressing policy from demonstration CSV files.", "armscye-train"};
  std::string demos_dir, policy, out, report_path;
  int k_min = 1, k_max = 10, k_limit = 20;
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
  app.add_option("--k-limit", k_limit,
                 "while BIC still falls at --k-max, try K up to this (<= --k-max: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--seed", seed, "k-means++ seed");
  addListOption(app, "--v-hint", v_hint, "direction towards the body (3 values: x,y,z)", 3);
  app.add_flag("--no-dz", no_dz, "do not learn the gripper z-rotation (hold the orientation)");
  app.add_option("--report", report_path, "text report (default: OUT.report.txt)");
  return runCli(app, argc, argv, [&]() -> int {
    if (report_path.empty())
      report_path = out + ".report.txt";
    try {
      return train(demos_dir, policy, out, report_path, k_min, k_max, k_limit, seed, v_hint, no_dz);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  });
}
