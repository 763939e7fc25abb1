// armscye-reproduce: runs the four experiments (armscye-elbow-angle, armscye-posture,
// armscye-interactive, armscye-tpgmm, found beside this program) one after the other, each with
// its episodes side by side on --jobs cores, and writes one report that sets every table and
// figure next to the paper's, with the wall time of each experiment.
//   --quick: few trials, 600-node sleeves, short limits (the CI check that every experiment
//   produces its outputs).
// Outputs in --out: <experiment>/ (each experiment's own outputs), results.json (exit status,
// wall time and the results of each), report.md.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/episode/experiment_support.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"

namespace {

using namespace armscye;

// Runs argv[0] with the arguments; returns the exit status (128 + signal when killed).
int runProgram(const std::vector<std::string>& args) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0)
    throw std::runtime_error("fork failed");
  if (pid == 0) {
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::perror(argv[0]);
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (WIFEXITED(status))
    return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A sub-report inside the combined one: headings one level down, image links into its folder.
std::string embed(const std::string& md, const std::string& folder) {
  std::string out;
  std::istringstream in(md);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#')
      line = "#" + line;
    std::size_t pos = 0;
    while ((pos = line.find("](", pos)) != std::string::npos) {
      const std::size_t start = pos + 2;
      if (line.compare(start, 4, "http") != 0 && line.compare(start, 1, "/") != 0)
        line.insert(start, folder + "/");
      pos = start;
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("All four experiments and one report", "armscye-reproduce");
  ExperimentOptions o;
  o.out = "out/reproduce";
  std::string demos = sourceTreePath("assets/demos");
  std::string dc = sourceTreePath("assets/policies/dressing_coordinate.json");
  std::string tp = sourceTreePath("assets/policies/tpgmm.json");
  std::string bin_dir;
  addExperimentOptions(app, o);
  app.add_option("--demos", demos, "demonstration CSV folder")->capture_default_str();
  app.add_option("--policy", dc, "dressing-coordinate policy")->capture_default_str();
  app.add_option("--tpgmm", tp, "TP-GMM policy")->capture_default_str();
  app.add_option("--bin-dir", bin_dir,
                 "folder of the experiment programs; default: beside this one");
  return runCli(app, argc, argv, [&]() -> int {
    validateExperimentOptions(o);
    for (const std::string& f : {dc, tp})
      if (!std::filesystem::is_regular_file(f))
        throw InputError(f + ": policy file not found");
    if (!std::filesystem::is_directory(demos))
      throw InputError(demos + ": demonstration folder not found");
    if (bin_dir.empty())
      bin_dir = std::filesystem::read_symlink("/proc/self/exe").parent_path().string();
    const std::filesystem::path out(o.out);
    std::filesystem::create_directories(out);
    const double t0 = wallClockSeconds();

    struct Experiment {
      std::string program, folder, title;
      std::vector<std::string> extra;
    };
    const std::vector<Experiment> experiments = {
        {"armscye-elbow-angle",
         "elbow-angle",
         "Table I, Fig. 10 and the strategy check",
         {"--demos", demos}},
        {"armscye-posture", "posture", "Table II, Fig. 11", {}},
        {"armscye-interactive", "interactive", "Fig. 15", {"--policy", dc}},
        {"armscye-tpgmm", "tpgmm", "Table IV", {"--policy", dc, "--tpgmm", tp}}};
    nlohmann::json results;
    results["experiment"] = "reproduce";
    results["quick"] = o.quick;
    results["seed"] = o.seed;
    std::vector<std::vector<std::string>> timing;
    std::string body;
    int failures = 0;
    for (const Experiment& e : experiments) {
      const std::filesystem::path prog = std::filesystem::path(bin_dir) / e.program;
      if (!std::filesystem::exists(prog))
        throw InputError(prog.string() + ": experiment program not found (--bin-dir)");
      std::vector<std::string> args = {
          prog.string(),          "--out",  (out / e.folder).string(), "--jobs",
          std::to_string(o.jobs), "--seed", std::to_string(o.seed)};
      if (o.quick)
        args.push_back("--quick");
      if (o.trials > 0) {
        args.push_back("--trials");
        args.push_back(std::to_string(o.trials));
      }
      args.insert(args.end(), e.extra.begin(), e.extra.end());
      std::printf("== %s\n", e.program.c_str());
      const double ts = wallClockSeconds();
      const int rc = runProgram(args);
      const double wall = wallClockSeconds() - ts;
      nlohmann::json sub = nlohmann::json::object();
      const std::filesystem::path rj = out / e.folder / "results.json";
      std::size_t episodes = 0;
      double episode_wall = 0.0;  // sum of the episodes' own wall times [s]
      double episode_sim = 0.0;   // sum of their simulated times [s]
      if (std::filesystem::exists(rj)) {
        sub = nlohmann::json::parse(readText(rj), nullptr, false);
        if (sub.is_object() && sub.contains("episodes")) {
          episodes = sub["episodes"].size();
          for (const nlohmann::json& l : sub["episodes"]) {
            episode_wall += l.value("wall_time_s", 0.0);
            if (l.contains("metrics"))
              episode_sim += l["metrics"].value("sim_time_s", 0.0);
          }
        } else if (sub.is_object() && sub.contains("cases"))
          episodes = sub["cases"].size() + 1;
        if (sub.is_object())
          sub.erase("episodes");  // the per-episode lines stay in the experiment's own file
      }
      if (rc != 0)
        ++failures;
      results["experiments"][e.folder] = {
          {"exit_status", rc}, {"wall_time_s", wall}, {"episodes", episodes}, {"results", sub}};
      results["experiments"][e.folder]["episodes_wall_time_sum_s"] = episode_wall;
      results["experiments"][e.folder]["episodes_sim_time_sum_s"] = episode_sim;
      timing.push_back({e.program, std::to_string(rc), fixed(wall, 1), std::to_string(episodes),
                        episode_wall > 0 ? fixed(episode_wall, 1) : "-",
                        episode_sim > 0 ? fixed(episode_sim, 1) : "-",
                        episode_wall > 0 && episodes
                            ? fixed(episode_wall / static_cast<double>(episodes), 2)
                            : "-"});
      body += "\n---\n\n";
      const std::filesystem::path rep = out / e.folder / "report.md";
      body += std::filesystem::exists(rep)
                  ? embed(readText(rep), e.folder)
                  : "**No report: the program exited with status " + std::to_string(rc) + ".**\n";
    }
    const double wall = wallClockSeconds() - t0;
    results["wall_time_s"] = wall;
    writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");

    std::string md = "# armscye: the paper's experiments in the twin\n\n";
    md += std::string(o.quick ? "**Quick run** (few trials, 600-node sleeves, short limits: a "
                                "check that every experiment runs, not a result). "
                              : "Full run. ") +
          "Every outcome is decided by the physics of the twin; the paper's numbers are copied "
          "from the paper and labelled \"paper\".\n\n";
    md += "## What took the time\n\n";
    md +=
        markdownTable({"experiment", "exit status", "wall time (s)", "episodes / stretches",
                       "sum of episode wall times (s)", "simulated time (s)", "wall s per episode"},
                      timing);
    md +=
        "\nTotal wall time: " + fixed(wall, 1) + " s (" + fixed(wall / 60.0, 1) +
        " min), workers: " + (o.jobs > 0 ? std::to_string(o.jobs) : std::string("all cores")) +
        ". Episodes run side by side in child processes, so an experiment's wall time is about the "
        "sum of its episodes' wall times divided by the workers; the posture experiment's "
        "stretches have no sleeve and are not episodes. The wall times depend on what else the "
        "machine runs.\n";
    md += body;
    writeFileAtomic((out / "report.md").string(), md);
    std::printf("armscye-reproduce: %d of %zu experiments failed, wall %.1f s, wrote %s\n",
                failures, experiments.size(), wall, (out / "report.md").string().c_str());
    return failures == 0 ? 0 : 1;
  });
}
