// armscye-tpgmm: Table IV of the paper. The dressing-coordinate policy against the TP-GMM
// baseline with everything else identical (base scenario, compliant human, seeded perturbations
// of the starting posture, calibration and friction; trial k gets the same draw for both
// policies). Success rate with Wilson 95% intervals, and the rate excluding gripper slips.
// Outputs in --out: results.json, methods.csv, table_IV.png, report.md,
// episodes/<name>/{results.json,timeseries.csv}.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/episode/experiment_support.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/report/figures.hpp"

namespace {

using namespace armscye;

struct PaperRow {
  const char* method;
  int trials, successes;
  const char* rate;
  const char* excluding_slip;
};
// The paper's Table IV (controllers/README.md §8).
const PaperRow kPaper[2] = {{"dressing coordinate", 12, 9, "75%", "90%"},
                            {"TP-GMM", 6, 3, "50%", "50%"}};

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Table IV: dressing coordinate vs TP-GMM", "armscye-tpgmm");
  ExperimentOptions o;
  o.out = "out/tpgmm";
  std::string scenario_path = sourceTreePath("assets/scenarios/default.yaml");
  std::string dc_path = sourceTreePath("assets/policies/dressing_coordinate.json");
  std::string tp_path = sourceTreePath("assets/policies/tpgmm.json");
  EpisodeSizeOptions size;
  addExperimentOptions(app, o);
  app.add_option("--scenario", scenario_path, "base scenario")->capture_default_str();
  app.add_option("--policy", dc_path, "dressing-coordinate policy")->capture_default_str();
  app.add_option("--tpgmm", tp_path, "TP-GMM policy")->capture_default_str();
  addEpisodeSizeOptions(app, size);
  return runCli(app, argc, argv, [&]() -> int {
    validateExperimentOptions(o);
    const double t0 = wallClockSeconds();
    const std::filesystem::path out(o.out);
    std::filesystem::create_directories(out);
    const int trials = o.trialsOr(20, 2);
    const PerturbationConfig pert;
    struct Method {
      std::string key, label;
      Scenario base;
    };
    std::vector<Method> methods = {
        {"dressing-coordinate", "dressing coordinate",
         loadScenarioWith(scenario_path, {"dressing-coordinate", dc_path})},
        {"tpgmm", "TP-GMM", loadScenarioWith(scenario_path, {"tpgmm", tp_path})}};
    std::vector<EpisodeJob> jobs;
    for (Method& m : methods) {
      Scenario& b = m.base;
      applyEpisodeSizeOptions(size, o.quick, b);
      b.scene.behaviour.mode = HumanMode::compliant;
      for (int trial = 0; trial < trials; ++trial) {
        EpisodeJob job;
        job.scenario = b;
        const Perturbation p = drawPerturbation(pert, o.seed, trial);
        applyPerturbation(job.scenario, p);
        job.name = m.key + "_t" + std::to_string(trial);
        job.params = {{"method", m.key}, {"trial", trial}, {"perturbation", perturbationJson(p)}};
        jobs.push_back(std::move(job));
      }
    }
    std::printf("armscye-tpgmm: %zu episodes (%d per method)\n", jobs.size(), trials);
    EpisodeRunConfig rc;
    rc.workers = o.jobs;
    rc.episodes_dir = (out / "episodes").string();
    const std::vector<nlohmann::json> lines = runEpisodes(jobs, rc);

    nlohmann::json results;
    results["experiment"] = "tpgmm";
    results["quick"] = o.quick;
    results["seed"] = o.seed;
    results["trials_per_method"] = trials;
    results["policies"] = {{"dressing-coordinate", dc_path}, {"tpgmm", tp_path}};
    std::vector<std::vector<double>> csv;
    std::vector<std::vector<std::string>> md_rows;
    std::vector<Bar> bars;
    std::vector<std::string> labels = {"success"};
    for (const nlohmann::json& l : lines) {
      const std::string outcome = l["outcome"];
      if (std::find(labels.begin(), labels.end(), outcome) == labels.end())
        labels.push_back(outcome);
    }
    std::sort(labels.begin() + 1, labels.end());
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      std::vector<nlohmann::json> mine;
      for (const nlohmann::json& l : lines)
        if (l["params"]["method"] == methods[mi].key)
          mine.push_back(l);
      const LabelTally t = tallyLines(mine);
      const WilsonInterval w = t.wilson();
      const std::optional<double> ex = t.rateExcluding("slip");
      results["methods"][methods[mi].key] = tallyJson(t);
      csv.push_back({static_cast<double>(mi), static_cast<double>(t.n),
                     static_cast<double>(t.successes), t.rate(), w.low, w.high, ex ? *ex : -1.0});
      std::string fails;
      for (const auto& [k, v] : t.labels)
        if (k != "success")
          fails += (fails.empty() ? "" : ", ") + k + " " + std::to_string(v);
      md_rows.push_back({methods[mi].label, std::to_string(t.n), std::to_string(t.successes),
                         rateWithInterval(t), ex ? percent(*ex) : "-",
                         fails.empty() ? "-" : fails});
      Bar b;
      b.label = methods[mi].label;
      for (const std::string& l : labels)
        b.stack.push_back(t.n ? static_cast<double>(t.count(l)) / static_cast<double>(t.n) : 0.0);
      b.interval = std::make_pair(w.low, w.high);
      bars.push_back(b);
    }
    writeCsvAtomic((out / "methods.csv").string(),
                   {"method_index", "trials", "successes", "success_rate", "wilson95_low",
                    "wilson95_high", "success_rate_excluding_slip"},
                   csv);
    {
      BarChartConfig bc;
      bc.plot.title = "Table IV (ours): outcomes per method; error bar = success 95% Wilson";
      bc.plot.y_label = "fraction of trials";
      bc.plot.y_range = std::make_pair(0.0, 1.05);
      bc.stack_labels = labels;
      writeImageAtomic((out / "table_IV.png").string(), barChart(bars, bc));
    }
    results["paper_table_IV"] = nlohmann::json::array();
    for (const PaperRow& p : kPaper)
      results["paper_table_IV"].push_back({{"method", p.method},
                                           {"trials", p.trials},
                                           {"successes", p.successes},
                                           {"success_rate", p.rate},
                                           {"excluding_slip", p.excluding_slip}});
    results["episodes"] = lines;
    const double wall = wallClockSeconds() - t0;
    results["wall_time_s"] = wall;
    writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");

    std::string md = "# Dressing coordinate vs TP-GMM (Table IV)\n\n";
    md += "Compliant mannequin, base scenario " + scenario_path + ", " + std::to_string(trials) +
          " trials per method with the same seeded perturbations (seed " + std::to_string(o.seed) +
          "; elbow angle and heading +-5 deg, calibration 5 mm / 1 deg, friction x(1 +- 0.2)); "
          "sleeve nodes " +
          std::to_string(methods[0].base.scene.target_nodes) + ".\n\n";
    md += "## Paper\n\n";
    {
      std::vector<std::vector<std::string>> rows;
      for (const PaperRow& p : kPaper)
        rows.push_back({std::string(p.method) + " (paper)", std::to_string(p.trials),
                        std::to_string(p.successes), p.rate, p.excluding_slip});
      md += markdownTable(
          {"method", "trials", "successes", "success rate", "excluding gripper slip"}, rows);
    }
    md += "\n## Ours\n\n";
    md += markdownTable({"method", "trials", "successes", "success rate [95% Wilson]",
                         "excluding gripper slip", "failures"},
                        md_rows);
    md += "\n![Table IV](table_IV.png)\n\nWall time: " + fixed(wall, 1) + " s.\n";
    writeFileAtomic((out / "report.md").string(), md);
    std::printf("armscye-tpgmm: wall %.1f s, wrote %s\n", wall,
                (out / "report.md").string().c_str());
    return 0;
  });
}
