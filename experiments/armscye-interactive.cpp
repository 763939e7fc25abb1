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

// Groups result lines by a predicate and tallies them.
template <class Pred>
LabelTally tallyWhere(const std::vector<nlohmann::json>& lines, Pred pred) {
  std::vector<nlohmann::json> sel;
  for (const nlohmann::json& l : lines)
    if (pred(l["params"]))
      sel.push_back(l);
  return tallyLines(sel);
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

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Fig. 15: interactive dressing over humans, garments and arms",
               "armscye-interactive");
  ExperimentOptions o;
  o.out = "out/interactive";
  std::string scenario_path = sourceTreePath("assets/scenarios/default.yaml");
  std::string policy_path = sourceTreePath("assets/policies/dressing_coordinate.json");
  EpisodeSizeOptions size;
  addExperimentOptions(app, o);
  app.add_option("--scenario", scenario_path, "base scenario")->capture_default_str();
  app.add_option("--policy", policy_path, "dressing-coordinate policy (trained on the mannequin)")
      ->capture_default_str();
  addEpisodeSizeOptions(app, size);
  return runCli(app, argc, argv, [&]() -> int {
    validateExperimentOptions(o);
    const double t0 = wallClockSeconds();
    const std::filesystem::path out(o.out);
    std::filesystem::create_directories(out);
    Scenario base = loadScenarioWith(scenario_path, {"dressing-coordinate", policy_path});
    applyEpisodeSizeOptions(size, o.quick, base);
    const int trials = o.trialsOr(4, 1);
    const PerturbationConfig pert;

    std::vector<EpisodeJob> jobs;
    for (const std::string& mode : kModes) {
      for (const std::string& garment : kGarments) {
        for (const std::string& arm : kArms) {
          for (int trial = 0; trial < trials; ++trial) {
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
            const Perturbation p = drawPerturbation(pert, o.seed, trial);
            applyPerturbation(s, p);
            job.name = mode + "_" + garment + "_" + arm + "_t" + std::to_string(trial);
            job.params = {{"mode", mode},
                          {"garment", garment},
                          {"arm", arm},
                          {"trial", trial},
                          {"perturbation", perturbationJson(p)}};
            jobs.push_back(std::move(job));
          }
        }
      }
    }
    std::printf("armscye-interactive: %zu episodes (%d per cell)\n", jobs.size(), trials);
    EpisodeRunConfig rc;
    rc.workers = o.jobs;
    rc.episodes_dir = (out / "episodes").string();
    const std::vector<nlohmann::json> lines = runEpisodes(jobs, rc);

    // --- tallies
    const LabelTally all = tallyLines(lines);
    std::vector<std::string> labels;  // every label seen: success first, then sorted
    labels.push_back("success");
    for (const auto& [k, v] : all.labels)
      if (k != "success")
        labels.push_back(k);

    nlohmann::json results;
    results["experiment"] = "interactive";
    results["quick"] = o.quick;
    results["seed"] = o.seed;
    results["trials_per_cell"] = trials;
    results["scenario"] = scenario_path;
    results["policy"] = policy_path;
    results["nodes"] = base.scene.target_nodes;
    results["overall"] = tallyJson(all);
    std::vector<std::vector<double>> csv_rows;
    std::vector<std::vector<std::string>> md_cells;
    for (std::size_t mi = 0; mi < kModes.size(); ++mi) {
      for (std::size_t gi = 0; gi < kGarments.size(); ++gi) {
        for (std::size_t ai = 0; ai < kArms.size(); ++ai) {
          const LabelTally t = tallyWhere(lines, [&](const nlohmann::json& p) {
            return p["mode"] == kModes[mi] && p["garment"] == kGarments[gi] &&
                   p["arm"] == kArms[ai];
          });
          results["cells"].push_back({{"mode", kModes[mi]},
                                      {"garment", kGarments[gi]},
                                      {"arm", kArms[ai]},
                                      {"tally", tallyJson(t)}});
          const WilsonInterval w = t.wilson();
          csv_rows.push_back({static_cast<double>(mi), static_cast<double>(gi),
                              static_cast<double>(ai), static_cast<double>(t.n),
                              static_cast<double>(t.successes), t.rate(), w.low, w.high});
          std::string fails;
          for (const auto& [k, v] : t.labels)
            if (k != "success")
              fails += (fails.empty() ? "" : ", ") + k + " " + std::to_string(v);
          md_cells.push_back({kModes[mi], kGarments[gi], kArms[ai],
                              std::to_string(t.successes) + "/" + std::to_string(t.n),
                              rateWithInterval(t), fails.empty() ? "-" : fails});
        }
      }
    }
    writeCsvAtomic((out / "cells.csv").string(),
                   {"mode_index", "garment_index", "arm_index", "n", "successes", "success_rate",
                    "wilson95_low", "wilson95_high"},
                   csv_rows);

    // --- figures: success per mode x garment, failure breakdown per mode, success per arm
    std::vector<Bar> bars;
    std::vector<std::vector<std::string>> md_mode_garment;
    for (const std::string& mode : kModes) {
      for (const std::string& garment : kGarments) {
        const LabelTally t = tallyWhere(lines, [&](const nlohmann::json& p) {
          return p["mode"] == mode && p["garment"] == garment;
        });
        const WilsonInterval w = t.wilson();
        bars.push_back({shortName(mode) + " " + shortName(garment),
                        {t.rate()},
                        std::make_pair(w.low, w.high)});
        md_mode_garment.push_back({mode, garment,
                                   std::to_string(t.successes) + "/" + std::to_string(t.n),
                                   rateWithInterval(t)});
      }
    }
    {
      BarChartConfig bc;
      bc.plot.title =
          "Fig. 15 (ours): success per human (C, NC, S) x garment (SR, LR, LS), 95% Wilson";
      bc.plot.y_label = "success rate";
      bc.plot.y_range = std::make_pair(0.0, 1.05);
      bc.plot.width_px = 1400;
      writeImageAtomic((out / "fig15_success.png").string(), barChart(bars, bc));
    }
    std::vector<Bar> fbars;
    std::vector<std::vector<std::string>> md_fail;
    for (const std::string& mode : kModes) {
      const LabelTally t =
          tallyWhere(lines, [&](const nlohmann::json& p) { return p["mode"] == mode; });
      Bar b;
      b.label = mode;
      std::vector<std::string> row = {mode, std::to_string(t.n)};
      for (const std::string& l : labels) {
        const double f = t.n ? static_cast<double>(t.count(l)) / static_cast<double>(t.n) : 0.0;
        b.stack.push_back(f);
        row.push_back(std::to_string(t.count(l)));
      }
      fbars.push_back(b);
      md_fail.push_back(row);
      results["per_mode"][mode] = tallyJson(t);
    }
    {
      BarChartConfig bc;
      bc.plot.title = "Outcomes per human mode (fraction of trials)";
      bc.plot.y_label = "fraction";
      bc.plot.y_range = std::make_pair(0.0, 1.05);
      bc.stack_labels = labels;
      writeImageAtomic((out / "fig15_failures.png").string(), barChart(fbars, bc));
    }
    std::vector<Bar> abars;
    std::vector<std::vector<std::string>> md_arm;
    for (const std::string& arm : kArms) {
      const LabelTally t =
          tallyWhere(lines, [&](const nlohmann::json& p) { return p["arm"] == arm; });
      const WilsonInterval w = t.wilson();
      abars.push_back({arm, {t.rate()}, std::make_pair(w.low, w.high)});
      md_arm.push_back(
          {arm, std::to_string(t.successes) + "/" + std::to_string(t.n), rateWithInterval(t)});
      results["per_arm"][arm] = tallyJson(t);
    }
    {
      BarChartConfig bc;
      bc.plot.title = "Success per arm (policy trained on the mannequin)";
      bc.plot.y_label = "success rate";
      bc.plot.y_range = std::make_pair(0.0, 1.05);
      writeImageAtomic((out / "fig15_arms.png").string(), barChart(abars, bc));
    }
    results["episodes"] = lines;
    const double wall = wallClockSeconds() - t0;
    results["wall_time_s"] = wall;
    writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");

    // --- report.md
    std::string md = "# Interactive dressing (Fig. 15)\n\n";
    md += "Policy: " + policy_path + " (trained on the mannequin). " + std::to_string(trials) +
          " trial(s) per cell, " + std::to_string(jobs.size()) + " episodes, sleeve nodes " +
          std::to_string(base.scene.target_nodes) + ", time limit " +
          fixed(base.limits.duration_s, 0) + " s. Perturbations per trial (seed " +
          std::to_string(o.seed) +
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
    md += markdownTable({"human", "garment", "successes", "rate [95% Wilson]"}, md_mode_garment);
    md +=
        "\nIn the figure: C compliant, NC non-compliant, S static; SR short rigid, LR long "
        "rigid, LS long soft sleeve.\n";
    md += "\n![success](fig15_success.png)\n\n## Ours: outcomes per human mode\n\n";
    {
      std::vector<std::string> h = {"human", "trials"};
      h.insert(h.end(), labels.begin(), labels.end());
      md += markdownTable(h, md_fail);
    }
    md += "\n![failures](fig15_failures.png)\n\n## Ours: per arm (Table III)\n\n";
    md += markdownTable({"arm", "successes", "rate [95% Wilson]"}, md_arm);
    md += "\n![arms](fig15_arms.png)\n\n## Every cell\n\n";
    md += markdownTable({"human", "garment", "arm", "successes", "rate [95% Wilson]", "failures"},
                        md_cells);
    md += "\nOverall: " + std::to_string(all.successes) + "/" + std::to_string(all.n) + " = " +
          rateWithInterval(all) + ". Wall time: " + fixed(wall, 1) + " s.\n";
    writeFileAtomic((out / "report.md").string(), md);
    std::printf("armscye-interactive: %zu/%zu successes, wall %.1f s, wrote %s\n", all.successes,
                all.n, wall, (out / "report.md").string().c_str());
    return 0;
  });
}
