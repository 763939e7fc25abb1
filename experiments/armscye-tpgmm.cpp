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

struct TpgmmConfig {
  ExperimentOptions o = {.out = "out/tpgmm"};  ///< --out, --quick, --jobs, --trials, --seed
  std::string scenario_path = sourceTreePath("assets/scenarios/default.yaml");  ///< base
  std::string dc_path = sourceTreePath("assets/policies/dressing_coordinate.json");
  std::string tp_path = sourceTreePath("assets/policies/tpgmm.json");
  EpisodeSizeOptions size;  ///< --nodes, --duration
  int trials() const { return o.trialsOr(20, 2); }
};

// A policy under test: its key (in names and results.json), its label, its base scenario.
struct Method {
  std::string key, label;
  Scenario base;
};

// One episode's typed key, in job order.
struct Trial {
  std::size_t method = 0;
  int trial = 0;
  Perturbation perturbation;
};

struct MethodStats {
  LabelTally tally;
  std::optional<double> excluding_slip;
};

void addOptions(CLI::App& app, TpgmmConfig& c) {
  addExperimentOptions(app, c.o);
  app.add_option("--scenario", c.scenario_path, "base scenario")->capture_default_str();
  app.add_option("--policy", c.dc_path, "dressing-coordinate policy")->capture_default_str();
  app.add_option("--tpgmm", c.tp_path, "TP-GMM policy")->capture_default_str();
  addEpisodeSizeOptions(app, c.size);
}

std::vector<Method> loadMethods(const TpgmmConfig& c) {
  std::vector<Method> methods = {
      {"dressing-coordinate", "dressing coordinate",
       loadScenarioWith(c.scenario_path, {"dressing-coordinate", c.dc_path})},
      {"tpgmm", "TP-GMM", loadScenarioWith(c.scenario_path, {"tpgmm", c.tp_path})}};
  for (Method& m : methods) {
    applyEpisodeSizeOptions(c.size, c.o.quick, m.base);
    m.base.scene.behaviour.mode = HumanMode::compliant;
  }
  return methods;
}

std::vector<Trial> makeTrials(const TpgmmConfig& c, std::size_t methods) {
  const PerturbationConfig pert;
  std::vector<Trial> trials;
  for (std::size_t m = 0; m < methods; ++m)
    for (int trial = 0; trial < c.trials(); ++trial)
      trials.push_back({m, trial, drawPerturbation(pert, c.o.seed, trial)});
  return trials;
}

std::vector<EpisodeJob> makeJobs(const std::vector<Method>& methods,
                                 const std::vector<Trial>& trials) {
  std::vector<EpisodeJob> jobs;
  for (const Trial& t : trials) {
    const Method& m = methods[t.method];
    EpisodeJob job;
    job.scenario = m.base;
    applyPerturbation(job.scenario, t.perturbation);
    job.name = m.key + "_t" + std::to_string(t.trial);
    job.params = {
        {"method", m.key}, {"trial", t.trial}, {"perturbation", perturbationJson(t.perturbation)}};
    jobs.push_back(std::move(job));
  }
  return jobs;
}

std::vector<MethodStats> analyse(std::size_t methods, const std::vector<Trial>& trials,
                                 const std::vector<EpisodeSummary>& summaries) {
  std::vector<MethodStats> stats;
  for (std::size_t mi = 0; mi < methods; ++mi) {
    MethodStats s;
    s.tally = tallyIf(summaries, [&](std::size_t i) { return trials[i].method == mi; });
    s.excluding_slip = s.tally.rateExcluding("slip");
    stats.push_back(s);
  }
  return stats;
}

void writeMethodsCsv(const std::filesystem::path& out, const std::vector<MethodStats>& stats) {
  std::vector<std::vector<double>> csv;
  for (std::size_t mi = 0; mi < stats.size(); ++mi) {
    const LabelTally& t = stats[mi].tally;
    const WilsonInterval w = t.wilson();
    csv.push_back({static_cast<double>(mi), static_cast<double>(t.n),
                   static_cast<double>(t.successes), t.rate(), w.low, w.high,
                   stats[mi].excluding_slip ? *stats[mi].excluding_slip : -1.0});
  }
  writeCsvAtomic((out / "methods.csv").string(),
                 {"method_index", "trials", "successes", "success_rate", "wilson95_low",
                  "wilson95_high", "success_rate_excluding_slip"},
                 csv);
}

void writeFigure(const std::filesystem::path& out, const std::vector<Method>& methods,
                 const std::vector<MethodStats>& stats, const std::vector<std::string>& labels) {
  std::vector<Bar> bars;
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    const LabelTally& t = stats[mi].tally;
    const WilsonInterval w = t.wilson();
    Bar b;
    b.label = methods[mi].label;
    for (const std::string& l : labels)
      b.stack.push_back(t.n ? static_cast<double>(t.count(l)) / static_cast<double>(t.n) : 0.0);
    b.interval = std::make_pair(w.low, w.high);
    bars.push_back(b);
  }
  BarChartConfig bc;
  bc.plot.title = "Table IV (ours): outcomes per method; error bar = success 95% Wilson";
  bc.plot.y_label = "fraction of trials";
  bc.plot.y_range = std::make_pair(0.0, 1.05);
  bc.stack_labels = labels;
  writeImageAtomic((out / "table_IV.png").string(), barChart(bars, bc));
}

nlohmann::json resultsJson(const TpgmmConfig& c, const std::vector<Method>& methods,
                           const std::vector<MethodStats>& stats,
                           const std::vector<EpisodeSummary>& summaries) {
  nlohmann::json results;
  results["experiment"] = "tpgmm";
  results["quick"] = c.o.quick;
  results["seed"] = c.o.seed;
  results["trials_per_method"] = c.trials();
  results["policies"] = {{"dressing-coordinate", c.dc_path}, {"tpgmm", c.tp_path}};
  for (std::size_t mi = 0; mi < methods.size(); ++mi)
    results["methods"][methods[mi].key] = tallyJson(stats[mi].tally);
  results["paper_table_IV"] = nlohmann::json::array();
  for (const PaperRow& p : kPaper)
    results["paper_table_IV"].push_back({{"method", p.method},
                                         {"trials", p.trials},
                                         {"successes", p.successes},
                                         {"success_rate", p.rate},
                                         {"excluding_slip", p.excluding_slip}});
  results["episodes"] = toJson(summaries);
  return results;
}

std::string reportMarkdown(const TpgmmConfig& c, const std::vector<Method>& methods,
                           const std::vector<MethodStats>& stats, double wall_s) {
  std::string md = "# Dressing coordinate vs TP-GMM (Table IV)\n\n";
  md += "Compliant mannequin, base scenario " + c.scenario_path + ", " +
        std::to_string(c.trials()) +
        " trials per method with the same seeded perturbations (seed " + std::to_string(c.o.seed) +
        "; elbow angle and heading +-5 deg, calibration 5 mm / 1 deg, friction x(1 +- 0.2)); "
        "sleeve nodes " +
        std::to_string(methods[0].base.scene.target_nodes) + ".\n\n";
  md += "## Paper\n\n";
  std::vector<std::vector<std::string>> paper_rows;
  for (const PaperRow& p : kPaper)
    paper_rows.push_back({std::string(p.method) + " (paper)", std::to_string(p.trials),
                          std::to_string(p.successes), p.rate, p.excluding_slip});
  md += markdownTable({"method", "trials", "successes", "success rate", "excluding gripper slip"},
                      paper_rows);
  md += "\n## Ours\n\n";
  std::vector<std::vector<std::string>> rows;
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    const LabelTally& t = stats[mi].tally;
    const std::optional<double>& ex = stats[mi].excluding_slip;
    rows.push_back({methods[mi].label, std::to_string(t.n), std::to_string(t.successes),
                    rateWithInterval(t), ex ? percent(*ex) : "-", failureCounts(t)});
  }
  md += markdownTable({"method", "trials", "successes", "success rate [95% Wilson]",
                       "excluding gripper slip", "failures"},
                      rows);
  md += "\n![Table IV](table_IV.png)\n\nWall time: " + fixed(wall_s, 1) + " s.\n";
  return md;
}

int run(const TpgmmConfig& c) {
  validateExperimentOptions(c.o);
  const double t0 = wallClockSeconds();
  const std::filesystem::path out(c.o.out);
  std::filesystem::create_directories(out);
  const std::vector<Method> methods = loadMethods(c);
  const std::vector<Trial> trials = makeTrials(c, methods.size());
  const std::vector<EpisodeJob> jobs = makeJobs(methods, trials);
  std::printf("armscye-tpgmm: %zu episodes (%d per method)\n", jobs.size(), c.trials());
  EpisodeRunConfig rc;
  rc.workers = c.o.jobs;
  rc.episodes_dir = (out / "episodes").string();
  const std::vector<EpisodeSummary> summaries = runEpisodes(jobs, rc);

  const std::vector<MethodStats> stats = analyse(methods.size(), trials, summaries);
  writeMethodsCsv(out, stats);
  writeFigure(out, methods, stats, labelsSuccessFirst(tallySummaries(summaries)));
  nlohmann::json results = resultsJson(c, methods, stats, summaries);
  const double wall = wallClockSeconds() - t0;
  results["wall_time_s"] = wall;
  writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");
  writeFileAtomic((out / "report.md").string(), reportMarkdown(c, methods, stats, wall));
  std::printf("armscye-tpgmm: wall %.1f s, wrote %s\n", wall, (out / "report.md").string().c_str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Table IV: dressing coordinate vs TP-GMM", "armscye-tpgmm");
  TpgmmConfig c;
  addOptions(app, c);
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
