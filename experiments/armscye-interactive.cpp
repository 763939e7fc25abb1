// armscye-interactive: Fig. 15 of the paper. Compliant, non-compliant (a seeded sideways push
// at the hand) and static (ablation: stretch off, arm held) humans x the three garments x the
// mannequin and the two humans of Table III, with the policy trained on the mannequin; N trials
// per cell with seeded perturbations of the starting posture, the calibration and the cloth
// friction (trial k gets the same draw in every cell, so cells are compared on equal terms).
// Outputs in --out: results.json, cells.csv, fig15_success.png (per human mode x garment),
// fig15_failures.png (outcome breakdown per human mode), fig15_arms.png, report.md,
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

const std::vector<std::string> kModes = {"compliant", "non_compliant", "static"};
const std::vector<std::string> kGarments = {"short_rigid_sleeve", "long_rigid_sleeve",
                                            "long_soft_sleeve"};
const std::vector<std::string> kArms = {"mannequin", "human1", "human2"};

struct InteractiveConfig {
  ExperimentOptions o = {.out = "out/interactive"};  ///< --out, --quick, --jobs, --trials, --seed
  std::string scenario_path = sourceTreePath("assets/scenarios/default.yaml");  ///< base
  /// dressing-coordinate policy, trained on the mannequin
  std::string policy_path = sourceTreePath("assets/policies/dressing_coordinate.json");
  EpisodeSizeOptions size;  ///< --nodes, --duration
  int trials() const { return o.trialsOr(4, 1); }
};

// One episode's typed key, in job order: indices into kModes, kGarments, kArms.
struct Trial {
  std::size_t mode = 0, garment = 0, arm = 0;
  int trial = 0;
  Perturbation perturbation;
};

// A group of trials in a table row or a bar: its name cells and its tally.
struct Group {
  std::vector<std::string> names;
  LabelTally tally;
};

struct Analysis {
  LabelTally all;
  std::vector<std::string> labels;  ///< every label seen: success first, then sorted
  std::vector<Group> cells;         ///< mode x garment x arm
  std::vector<Group> mode_garment;  ///< mode x garment
  std::vector<Group> modes, arms;
};

void addOptions(CLI::App& app, InteractiveConfig& c) {
  addExperimentOptions(app, c.o);
  app.add_option("--scenario", c.scenario_path, "base scenario")->capture_default_str();
  app.add_option("--policy", c.policy_path, "dressing-coordinate policy (trained on the mannequin)")
      ->capture_default_str();
  addEpisodeSizeOptions(app, c.size);
}

// Bar labels short enough not to overlap.
std::string shortName(const std::string& name) {
  if (name == "compliant")
    return "C";
  if (name == "non_compliant")
    return "NC";
  if (name == "static")
    return "S";
  if (name == "short_rigid_sleeve")
    return "SR";
  if (name == "long_rigid_sleeve")
    return "LR";
  if (name == "long_soft_sleeve")
    return "LS";
  return name;
}

std::vector<Trial> makeTrials(const InteractiveConfig& c) {
  const PerturbationConfig pert;
  std::vector<Trial> trials;
  for (std::size_t mi = 0; mi < kModes.size(); ++mi)
    for (std::size_t gi = 0; gi < kGarments.size(); ++gi)
      for (std::size_t ai = 0; ai < kArms.size(); ++ai)
        for (int trial = 0; trial < c.trials(); ++trial)
          trials.push_back({mi, gi, ai, trial, drawPerturbation(pert, c.o.seed, trial)});
  return trials;
}

EpisodeJob makeJob(const Scenario& base, const Trial& t) {
  const std::string& mode = kModes[t.mode];
  const std::string& garment = kGarments[t.garment];
  const std::string& arm = kArms[t.arm];
  EpisodeJob job;
  Scenario& s = job.scenario;
  s = base;
  s.scene.arm_body = armPreset(armPresetFromName(arm));
  s.scene.garment = garmentPresetFromName(garment);
  s.scene.material = materialPreset(s.scene.garment);
  s.scene.garment_file.clear();
  s.scene.behaviour.mode = mode == "static"          ? HumanMode::static_arm
                           : mode == "non_compliant" ? HumanMode::non_compliant
                                                     : HumanMode::compliant;
  s.controller.stretch_enabled = mode != "static";
  applyPerturbation(s, t.perturbation);
  job.name = mode + "_" + garment + "_" + arm + "_t" + std::to_string(t.trial);
  job.params = {{"mode", mode},
                {"garment", garment},
                {"arm", arm},
                {"trial", t.trial},
                {"perturbation", perturbationJson(t.perturbation)}};
  return job;
}

Analysis analyse(const std::vector<Trial>& trials, const std::vector<EpisodeSummary>& summaries) {
  Analysis a;
  a.all = tallySummaries(summaries);
  a.labels = labelsSuccessFirst(a.all);
  const auto group = [&](std::vector<std::string> names, auto keep) {
    return Group{std::move(names),
                 tallyIf(summaries, [&](std::size_t i) { return keep(trials[i]); })};
  };
  for (std::size_t mi = 0; mi < kModes.size(); ++mi) {
    for (std::size_t gi = 0; gi < kGarments.size(); ++gi) {
      for (std::size_t ai = 0; ai < kArms.size(); ++ai)
        a.cells.push_back(group({kModes[mi], kGarments[gi], kArms[ai]}, [&](const Trial& t) {
          return t.mode == mi && t.garment == gi && t.arm == ai;
        }));
      a.mode_garment.push_back(group({kModes[mi], kGarments[gi]}, [&](const Trial& t) {
        return t.mode == mi && t.garment == gi;
      }));
    }
    a.modes.push_back(group({kModes[mi]}, [&](const Trial& t) { return t.mode == mi; }));
  }
  for (std::size_t ai = 0; ai < kArms.size(); ++ai)
    a.arms.push_back(group({kArms[ai]}, [&](const Trial& t) { return t.arm == ai; }));
  return a;
}

void writeCellsCsv(const std::filesystem::path& out, const Analysis& a) {
  std::vector<std::vector<double>> rows;
  std::size_t k = 0;
  for (std::size_t mi = 0; mi < kModes.size(); ++mi) {
    for (std::size_t gi = 0; gi < kGarments.size(); ++gi) {
      for (std::size_t ai = 0; ai < kArms.size(); ++ai) {
        const LabelTally& t = a.cells[k++].tally;
        const WilsonInterval w = t.wilson();
        rows.push_back({static_cast<double>(mi), static_cast<double>(gi), static_cast<double>(ai),
                        static_cast<double>(t.n), static_cast<double>(t.successes), t.rate(), w.low,
                        w.high});
      }
    }
  }
  writeCsvAtomic((out / "cells.csv").string(),
                 {"mode_index", "garment_index", "arm_index", "n", "successes", "success_rate",
                  "wilson95_low", "wilson95_high"},
                 rows);
}

// A success-rate bar with its Wilson interval.
Bar successBar(const std::string& label, const LabelTally& t) {
  const WilsonInterval w = t.wilson();
  return {label, {t.rate()}, std::make_pair(w.low, w.high)};
}

void writeFigures(const std::filesystem::path& out, const Analysis& a) {
  std::vector<Bar> bars;
  for (const Group& g : a.mode_garment)
    bars.push_back(successBar(shortName(g.names[0]) + " " + shortName(g.names[1]), g.tally));
  BarChartConfig bc;
  bc.plot.title = "Fig. 15 (ours): success per human (C, NC, S) x garment (SR, LR, LS), 95% Wilson";
  bc.plot.y_label = "success rate";
  bc.plot.y_range = std::make_pair(0.0, 1.05);
  bc.plot.width_px = 1400;
  writeImageAtomic((out / "fig15_success.png").string(), barChart(bars, bc));

  std::vector<Bar> fbars;
  for (const Group& g : a.modes) {
    Bar b;
    b.label = g.names[0];
    for (const std::string& l : a.labels)
      b.stack.push_back(
          g.tally.n ? static_cast<double>(g.tally.count(l)) / static_cast<double>(g.tally.n) : 0.0);
    fbars.push_back(b);
  }
  BarChartConfig fc;
  fc.plot.title = "Outcomes per human mode (fraction of trials)";
  fc.plot.y_label = "fraction";
  fc.plot.y_range = std::make_pair(0.0, 1.05);
  fc.stack_labels = a.labels;
  writeImageAtomic((out / "fig15_failures.png").string(), barChart(fbars, fc));

  std::vector<Bar> abars;
  for (const Group& g : a.arms)
    abars.push_back(successBar(g.names[0], g.tally));
  BarChartConfig ac;
  ac.plot.title = "Success per arm (policy trained on the mannequin)";
  ac.plot.y_label = "success rate";
  ac.plot.y_range = std::make_pair(0.0, 1.05);
  writeImageAtomic((out / "fig15_arms.png").string(), barChart(abars, ac));
}

nlohmann::json resultsJson(const InteractiveConfig& c, const Scenario& base, const Analysis& a,
                           const std::vector<EpisodeSummary>& summaries) {
  nlohmann::json results;
  results["experiment"] = "interactive";
  results["quick"] = c.o.quick;
  results["seed"] = c.o.seed;
  results["trials_per_cell"] = c.trials();
  results["scenario"] = c.scenario_path;
  results["policy"] = c.policy_path;
  results["nodes"] = base.scene.target_nodes;
  results["overall"] = tallyJson(a.all);
  for (const Group& g : a.cells)
    results["cells"].push_back({{"mode", g.names[0]},
                                {"garment", g.names[1]},
                                {"arm", g.names[2]},
                                {"tally", tallyJson(g.tally)}});
  for (const Group& g : a.modes)
    results["per_mode"][g.names[0]] = tallyJson(g.tally);
  for (const Group& g : a.arms)
    results["per_arm"][g.names[0]] = tallyJson(g.tally);
  results["episodes"] = toJson(summaries);
  return results;
}

// Table rows: the group's names, then "successes/n" and the rate with its interval.
std::vector<std::vector<std::string>> rateRows(const std::vector<Group>& groups,
                                               bool with_failures = false) {
  std::vector<std::vector<std::string>> rows;
  for (const Group& g : groups) {
    std::vector<std::string> row = g.names;
    row.push_back(std::to_string(g.tally.successes) + "/" + std::to_string(g.tally.n));
    row.push_back(rateWithInterval(g.tally));
    if (with_failures)
      row.push_back(failureCounts(g.tally));
    rows.push_back(row);
  }
  return rows;
}

std::string outcomesTable(const Analysis& a) {
  std::vector<std::vector<std::string>> rows;
  for (const Group& g : a.modes) {
    std::vector<std::string> row = {g.names[0], std::to_string(g.tally.n)};
    for (const std::string& l : a.labels)
      row.push_back(std::to_string(g.tally.count(l)));
    rows.push_back(row);
  }
  std::vector<std::string> h = {"human", "trials"};
  h.insert(h.end(), a.labels.begin(), a.labels.end());
  return markdownTable(h, rows);
}

std::string reportMarkdown(const InteractiveConfig& c, const Scenario& base, std::size_t episodes,
                           const Analysis& a, double wall_s) {
  std::string md = "# Interactive dressing (Fig. 15)\n\n";
  md += "Policy: " + c.policy_path + " (trained on the mannequin). " + std::to_string(c.trials()) +
        " trial(s) per cell, " + std::to_string(episodes) + " episodes, sleeve nodes " +
        std::to_string(base.scene.target_nodes) + ", time limit " +
        fixed(base.limits.duration_s, 0) + " s. Perturbations per trial (seed " +
        std::to_string(c.o.seed) +
        "): starting elbow angle and upper-arm heading +-5 deg, calibration noise 5 mm / 1 deg "
        "(std dev per axis), cloth friction x(1 +- 0.2); non-compliant: a constant sideways push "
        "of 2-5 N at the hand. Static = ablation: stretch disabled, arm held.\n\n";
  md += "## Paper (qualitative, Fig. 15)\n\n";
  md +=
      "- compliant: dressing succeeds with all three garments;\n"
      "- non-compliant (the person moves in other directions): dressing still succeeds;\n"
      "- static ablation: with a small elbow angle the cloth tends to get stuck at the elbow.\n"
      "The paper gives no success rates for these conditions.\n\n";
  md += "## Ours: per human mode x garment\n\n";
  md += markdownTable({"human", "garment", "successes", "rate [95% Wilson]"},
                      rateRows(a.mode_garment));
  md +=
      "\nIn the figure: C compliant, NC non-compliant, S static; SR short rigid, LR long "
      "rigid, LS long soft sleeve.\n";
  md += "\n![success](fig15_success.png)\n\n## Ours: outcomes per human mode\n\n";
  md += outcomesTable(a);
  md += "\n![failures](fig15_failures.png)\n\n## Ours: per arm (Table III)\n\n";
  md += markdownTable({"arm", "successes", "rate [95% Wilson]"}, rateRows(a.arms));
  md += "\n![arms](fig15_arms.png)\n\n## Every cell\n\n";
  md += markdownTable({"human", "garment", "arm", "successes", "rate [95% Wilson]", "failures"},
                      rateRows(a.cells, true));
  md += "\nOverall: " + std::to_string(a.all.successes) + "/" + std::to_string(a.all.n) + " = " +
        rateWithInterval(a.all) + ". Wall time: " + fixed(wall_s, 1) + " s.\n";
  return md;
}

int run(const InteractiveConfig& c) {
  validateExperimentOptions(c.o);
  const double t0 = wallClockSeconds();
  const std::filesystem::path out(c.o.out);
  std::filesystem::create_directories(out);
  Scenario base = loadScenarioWith(c.scenario_path, {"dressing-coordinate", c.policy_path});
  applyEpisodeSizeOptions(c.size, c.o.quick, base);
  const std::vector<Trial> trials = makeTrials(c);
  std::vector<EpisodeJob> jobs;
  jobs.reserve(trials.size());
  for (const Trial& t : trials)
    jobs.push_back(makeJob(base, t));
  std::printf("armscye-interactive: %zu episodes (%d per cell)\n", jobs.size(), c.trials());
  EpisodeRunConfig rc;
  rc.workers = c.o.jobs;
  rc.episodes_dir = (out / "episodes").string();
  const std::vector<EpisodeSummary> summaries = runEpisodes(jobs, rc);

  const Analysis a = analyse(trials, summaries);
  writeCellsCsv(out, a);
  writeFigures(out, a);
  nlohmann::json results = resultsJson(c, base, a, summaries);
  const double wall = wallClockSeconds() - t0;
  results["wall_time_s"] = wall;
  writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");
  writeFileAtomic((out / "report.md").string(), reportMarkdown(c, base, jobs.size(), a, wall));
  std::printf("armscye-interactive: %zu/%zu successes, wall %.1f s, wrote %s\n", a.all.successes,
              a.all.n, wall, (out / "report.md").string().c_str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Fig. 15: interactive dressing over humans, garments and arms",
               "armscye-interactive");
  InteractiveConfig c;
  addOptions(app, c);
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
