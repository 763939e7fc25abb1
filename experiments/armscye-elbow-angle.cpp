// armscye-elbow-angle: Table I and Fig. 10 of the paper, and the physics check it could not run.
//   1. For each demonstration: the transition point (middle of the elbow segment of the
//      demonstration's path, projected on the arm plane) and its signed distance to the elbow
//      (positive = inner side, towards the elbow arc's centre).
//   2. At psi from --psi-min to --psi-max: a forced inner and a forced outer knot path on a
//      static arm without stretch; success and executed path length of each, and the crossover
//      angle (the smallest psi from which the inner strategy succeeds at every larger psi).
// Outputs in --out: results.json, table_I.csv, strategies.csv, fig10_paths.png,
// strategies.png, report.md, episodes/<name>/{results.json,timeseries.csv}.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "controllers/dressing_coordinate.hpp"
#include "engine/episode/experiment_support.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/demonstration_csv.hpp"
#include "engine/report/figures.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace {

using namespace armscye;
constexpr double kDeg = M_PI / 180.0;

// The paper's Table I (controllers/README.md §8).
const std::vector<double> kPaperPsiDeg = {80.47, 81.65, 87.49, 106.07, 143.46, 149.30};
const std::vector<double> kPaperDistanceM = {-0.099, -0.11, -0.10, -0.07, 0.107, 0.105};

// Arm-plane coordinates with the origin at the elbow: x along elbow -> shoulder, y in the plane
// towards the forearm's side (the inner side of the elbow).
struct PlaneFrame {
  Eigen::Vector3d o, ex, ey, v;
  Eigen::Vector2d operator()(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - o;
    return {d.dot(ex), d.dot(ey)};
  }
};

PlaneFrame planeFrame(const DressingFrame& f) {
  PlaneFrame p;
  p.o = f.posture.p_e;
  p.v = f.v;
  p.ex = (f.posture.p_s - f.posture.p_e).normalized();
  Eigen::Vector3d h = f.posture.p_h - f.posture.p_e;
  h -= h.dot(p.ex) * p.ex;
  h -= h.dot(p.v) * p.v;
  p.ey = h.norm() > 1e-9 ? h.normalized() : p.v.cross(p.ex).normalized();
  return p;
}

struct TransitionPoint {
  std::string demo;
  double psi_deg = 0.0;
  bool found = false;
  double distance_m = 0.0;  ///< signed: + inner
  Eigen::Vector3d x_arm = Eigen::Vector3d::Zero();
};

TransitionPoint transitionPoint(const Demonstration& demo, const DressingCurveConfig& curve) {
  TransitionPoint tp;
  tp.demo = demo.name;
  const DressingFrame f = makeDressingFrame(demo.posture, Eigen::Vector3d::UnitZ(), curve);
  tp.psi_deg = f.psi / kDeg;
  std::vector<std::size_t> elbow;
  for (std::size_t i = 0; i < demo.x.size(); ++i) {
    CurveSegment seg = CurveSegment::forearm;
    toDressingCoordinate(f, demo.x[i], &seg);
    if (seg == CurveSegment::elbow)
      elbow.push_back(i);
  }
  if (elbow.empty())
    return tp;
  // middle of the elbow segment by arc length along the demonstrated path
  std::vector<double> len(elbow.size(), 0.0);
  for (std::size_t k = 1; k < elbow.size(); ++k)
    len[k] = len[k - 1] + (demo.x[elbow[k]] - demo.x[elbow[k - 1]]).norm();
  std::size_t mid = 0;
  for (std::size_t k = 0; k < elbow.size(); ++k) {
    if (std::abs(len[k] - 0.5 * len.back()) < std::abs(len[mid] - 0.5 * len.back()))
      mid = k;
  }
  const Eigen::Vector3d x = demo.x[elbow[mid]];
  tp.x_arm = x - f.v * (x - f.posture.p_h).dot(f.v);  // (11)
  const Eigen::Vector3d d = tp.x_arm - f.posture.p_e;
  const Eigen::Vector3d inner = f.c - f.posture.p_e;  // the arc centre is on the inner side
  tp.distance_m = (d.dot(inner) >= 0.0 ? 1.0 : -1.0) * d.norm();
  tp.found = true;
  return tp;
}

// The forced knot path of one strategy: turn the gripper to the inner (+1) or outer (-1) side
// before the elbow, hold it there past the elbow, return to the start angle at the shoulder.
// The sign of the turn is computed from the dressing frame of the scene's initial posture.
struct ForcedPath {
  KnotPath knots;
  double s_he = 0.0, s_es = 0.0;
  double psi_deg = 0.0;
};

ForcedPath forcedPath(const Scenario& scenario, int side, double turn_rad) {
  DressingSceneConfig c = scenario.scene;
  c.with_cloth = false;  // geometry only: placement and the grasp point's direction
  const DressingScene scene(c);
  const Eigen::Isometry3d& W_T_B = c.W_T_B_D;
  const ArmPosture P = scene.initialPostureD();
  const Eigen::Vector3d x0 = W_T_B.inverse() * scene.model().W_p_grasp0;
  const DressingCoordinateParams& params = scenario.policy.knot_params;
  const DressingFrame f = makeDressingFrame(P, params.v_hint, params.curve);
  ForcedPath out;
  out.psi_deg = f.psi / kDeg;
  out.s_he = f.length > 0 ? f.d1 / f.length : 0.5;
  out.s_es = f.length > 0 ? (f.d1 + f.r * f.arc_angle) / f.length : 0.5;
  const double s_mid = 0.5 * (out.s_he + out.s_es);
  const DressingCoordinate start = toDressingCoordinate(f, x0);
  // Which turn puts the gripper on the inner side at the middle of the arc?
  Eigen::Vector3d tangent;
  const Eigen::Vector3d xc = curvePoint(f, s_mid, &tangent);
  const Eigen::Vector3d x_plus = fromDressingCoordinate(f, {s_mid, start.l, start.theta + M_PI_2});
  const Eigen::Vector3d inward = f.c - xc;  // towards the arc centre
  const double plus_is_inner = (x_plus - xc).dot(inward) > 0.0 ? 1.0 : -1.0;
  const double turn = static_cast<double>(side) * plus_is_inner * turn_rad;
  const double s1 = std::max(0.02, out.s_he - 0.1);
  const double s3 = std::min(0.98, std::max(out.s_es + 0.1, s_mid + 0.02));
  const double s2 = std::clamp(s_mid, s1 + 0.01, s3 - 0.01);
  out.knots.s = {0.0, s1, s2, s3, 1.0};
  out.knots.delta_l = {0.0, 0.0, 0.0, 0.0, 0.0};
  out.knots.delta_theta = {0.0, turn, turn, turn, 0.0};
  return out;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Table I / Fig. 10: elbow angle vs inner and outer strategy", "armscye-elbow-angle");
  ExperimentOptions o;
  o.out = "out/elbow-angle";
  std::string scenario_path = sourceTreePath("assets/scenarios/demo_search.yaml");
  std::string demos_dir = sourceTreePath("assets/demos");
  double psi_min = 60.0, psi_max = 180.0, psi_step = 10.0;
  EpisodeSizeOptions size;
  size.quick_duration_s = 9.0;
  double turn_deg = 45.0;
  double psi_cap = 179.0;
  addExperimentOptions(app, o);
  app.add_option("--scenario", scenario_path, "base scenario (static arm, knot path)")
      ->capture_default_str();
  app.add_option("--demos", demos_dir, "demonstration CSV folder (Table I)")->capture_default_str();
  app.add_option("--psi-min", psi_min, "smallest elbow angle [deg]")->capture_default_str();
  app.add_option("--psi-max", psi_max, "largest elbow angle [deg]")->capture_default_str();
  app.add_option("--psi-step", psi_step, "elbow-angle step [deg]")->capture_default_str();
  app.add_option("--turn-deg", turn_deg,
                 "turn of the gripper about the progress curve towards the inner / outer side; "
                 "at 90 deg the Panda's fingers reach the arm")
      ->capture_default_str();
  app.add_option("--psi-cap", psi_cap, "largest elbow angle the twin runs (180 has no arm plane)")
      ->capture_default_str();
  addEpisodeSizeOptions(app, size, false);
  return runCli(app, argc, argv, [&]() -> int {
    validateExperimentOptions(o);
    if (!(psi_cap >= 30.0 && psi_cap <= 179.0))
      throw InputError("--psi-cap: expected 30 to 179 deg");
    if (!(turn_deg > 0.0 && turn_deg <= 120.0))
      throw InputError("--turn-deg: expected (0, 120] deg");
    if (!(psi_step > 0.0) || !(psi_min >= 30.0) || !(psi_max <= 180.0) || psi_min > psi_max)
      throw InputError("--psi-min/--psi-max/--psi-step: need 30 <= min <= max <= 180, step > 0");
    const double t0 = wallClockSeconds();
    std::filesystem::create_directories(o.out);
    const std::filesystem::path out(o.out);

    // --- Table I from the demonstrations
    std::vector<Demonstration> demos;
    try {
      demos = readDemonstrationDir(demos_dir);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(demos_dir + ": " + e.what());
    }
    Scenario base = loadScenarioWith(scenario_path, {"knot-path", std::nullopt});
    const DressingCurveConfig curve = base.policy.knot_params.curve;
    std::vector<TransitionPoint> tps;
    tps.reserve(demos.size());
    for (const Demonstration& d : demos)
      tps.push_back(transitionPoint(d, curve));
    std::sort(tps.begin(), tps.end(), [](const TransitionPoint& a, const TransitionPoint& b) {
      return a.psi_deg < b.psi_deg;
    });

    // --- physics check: forced inner and outer paths
    std::vector<double> psis;
    for (double p = psi_min; p <= psi_max + 1e-9; p += psi_step)
      psis.push_back(p);
    if (o.quick && psis.size() > 3)
      psis = {psis.front(), psis[psis.size() / 2], psis.back()};
    const int trials = o.trialsOr(1, 1);
    applyEpisodeSizeOptions(size, o.quick, base);
    base.scene.behaviour.mode = HumanMode::static_arm;
    base.controller.stretch_enabled = false;

    std::vector<EpisodeJob> jobs;
    for (double psi : psis) {
      for (int side : {+1, -1, 0}) {
        for (int trial = 0; trial < trials; ++trial) {
          EpisodeJob job;
          job.scenario = base;
          // psi = 180 deg has no arm plane; the twin runs it at 179 deg
          const double psi_run = std::min(psi, psi_cap);
          job.scenario.scene.elbow_angle = psi_run * kDeg;
          if (trial > 0) {
            PerturbationConfig pc;  // repetitions: calibration and friction only, psi unchanged
            pc.elbow_angle_deg = 0.0;
            pc.upper_arm_yaw_deg = 0.0;
            applyPerturbation(job.scenario, drawPerturbation(pc, o.seed, trial));
          }
          ForcedPath fp;
          try {
            fp = forcedPath(job.scenario, side, turn_deg * kDeg);
          } catch (const std::exception& e) {
            throw InputError(scenario_path + ": psi " + fixed(psi, 0) + " deg: " + e.what());
          }
          job.scenario.policy.type = PolicyType::knot_path;
          job.scenario.policy.knots = fp.knots;
          const std::string strategy = side > 0 ? "inner" : side < 0 ? "outer" : "over";
          job.name = "psi" + fixed(psi, 0) + "_" + strategy +
                     (trials > 1 ? "_t" + std::to_string(trial) : "");
          job.params = {
              {"psi_deg", psi},
              {"psi_run_deg", psi_run},
              {"strategy", strategy},
              {"trial", trial},
              {"knots_s", fp.knots.s},
              {"knots_delta_theta_deg", std::vector<double>{0.0, fp.knots.delta_theta[1] / kDeg,
                                                            fp.knots.delta_theta[2] / kDeg,
                                                            fp.knots.delta_theta[3] / kDeg, 0.0}}};
          jobs.push_back(job);
        }
      }
    }
    std::printf("armscye-elbow-angle: %zu demonstrations, %zu episodes\n", demos.size(),
                jobs.size());
    EpisodeRunConfig rc;
    rc.workers = o.jobs;
    rc.episodes_dir = (out / "episodes").string();
    const std::vector<nlohmann::json> lines = runEpisodes(jobs, rc);

    // --- per (psi, strategy) summary
    struct Cell {
      double psi;
      std::string strategy;
      LabelTally tally;
      double path_len = 0.0;  // mean over trials [m]
      std::vector<std::string> outcomes;
    };
    std::vector<Cell> cells;
    for (double psi : psis) {
      for (const char* strategy : {"inner", "outer", "over"}) {
        Cell c{psi, strategy, {}, 0.0, {}};
        std::vector<nlohmann::json> mine;
        for (const nlohmann::json& l : lines) {
          if (std::abs(l["params"]["psi_deg"].get<double>() - psi) < 1e-9 &&
              l["params"]["strategy"] == strategy)
            mine.push_back(l);
        }
        c.tally = tallyLines(mine);
        for (const nlohmann::json& l : mine) {
          c.outcomes.push_back(l["outcome"]);
          if (l.contains("metrics"))
            c.path_len +=
                l["metrics"]["path_length_m"].get<double>() / static_cast<double>(mine.size());
        }
        cells.push_back(c);
      }
    }
    const auto cell_of = [&](double psi, const std::string& s) -> const Cell& {
      for (const Cell& c : cells)
        if (c.psi == psi && c.strategy == s)
          return c;
      throw std::logic_error("no cell");
    };
    // crossover: smallest psi from which inner succeeds at every larger tested psi
    std::optional<double> crossover, first_inner;
    for (auto it = psis.rbegin(); it != psis.rend(); ++it) {
      const Cell& c = cell_of(*it, "inner");
      if (c.tally.successes == c.tally.n && c.tally.n > 0)
        crossover = *it;
      else
        break;
    }
    for (double psi : psis) {
      if (cell_of(psi, "inner").tally.successes > 0) {
        first_inner = psi;
        break;
      }
    }

    // --- CSVs
    std::vector<std::vector<double>> t1rows;
    t1rows.reserve(tps.size());
    for (const TransitionPoint& tp : tps)
      t1rows.push_back({tp.psi_deg, tp.found ? tp.distance_m : std::nan(""), tp.found ? 1.0 : 0.0});
    // writeCsvAtomic wants finite cells: write -999 for "no elbow segment" (flagged by found=0)
    for (auto& r : t1rows)
      if (!std::isfinite(r[1]))
        r[1] = -999.0;
    writeCsvAtomic((out / "table_I.csv").string(), {"psi_deg", "distance_m", "found"}, t1rows);
    std::vector<std::vector<double>> srows;
    srows.reserve(cells.size());
    for (const Cell& c : cells)
      srows.push_back({c.psi,
                       c.strategy == "inner"   ? 1.0
                       : c.strategy == "outer" ? -1.0
                                               : 0.0,
                       static_cast<double>(c.tally.n), static_cast<double>(c.tally.successes),
                       c.path_len});
    writeCsvAtomic((out / "strategies.csv").string(),
                   {"psi_deg", "side", "trials", "successes", "path_length_m"}, srows);

    // --- Fig. 10: demonstrations on the arm plane, aligned at the elbow
    std::vector<Series> series;
    std::vector<PointAnnotation> points;
    for (std::size_t i = 0; i < demos.size(); ++i) {
      const DressingFrame f = makeDressingFrame(demos[i].posture, Eigen::Vector3d::UnitZ(), curve);
      const PlaneFrame pf = planeFrame(f);
      Series arm, path;
      const Colour col = paletteColour(i);
      for (const Eigen::Vector3d& p : {f.posture.p_h, f.posture.p_e, f.posture.p_s}) {
        const Eigen::Vector2d q = pf(p);
        arm.x.push_back(q.x());
        arm.y.push_back(q.y());
      }
      arm.colour = col;
      arm.thickness_px = 4;
      for (const Eigen::Vector3d& x : demos[i].x) {
        const Eigen::Vector2d q = pf(x);
        path.x.push_back(q.x());
        path.y.push_back(q.y());
      }
      path.colour = col;
      path.line = LineStyle::dashed;
      path.label = "psi " + fixed(f.psi / kDeg, 1);
      series.push_back(arm);
      series.push_back(path);
      const TransitionPoint tp = transitionPoint(demos[i], curve);
      if (tp.found) {
        const Eigen::Vector2d q = pf(tp.x_arm);
        points.push_back({fixed(tp.distance_m, 3), q.x(), q.y(), col, Marker::cross, 9});
      }
    }
    if (!series.empty()) {
      PlotConfig pc;
      pc.title = "Fig. 10 (ours): demonstrations on the arm plane, transition points";
      pc.x_label = "along elbow->shoulder [m]";
      pc.y_label = "towards the inner side [m]";
      writeImageAtomic((out / "fig10_paths.png").string(), pathPlot(series, points, pc));
    }
    {
      std::vector<Series> s(4);
      s[0].label = "inner: path length";
      s[1].label = "outer: path length";
      s[2].label = "inner: success (x0.5 m)";
      s[3].label = "outer: success (x0.5 m)";
      for (double psi : psis) {
        for (int k = 0; k < 2; ++k) {
          const Cell& c = cell_of(psi, k == 0 ? "inner" : "outer");
          s[static_cast<std::size_t>(k)].x.push_back(psi);
          s[static_cast<std::size_t>(k)].y.push_back(c.path_len);
          s[static_cast<std::size_t>(k) + 2].x.push_back(psi);
          s[static_cast<std::size_t>(k) + 2].y.push_back(0.5 * c.tally.rate());
        }
      }
      s[2].line = s[3].line = LineStyle::none;
      s[2].marker = Marker::circle;
      s[3].marker = Marker::square;
      s[0].marker = s[1].marker = Marker::triangle;
      PlotConfig pc;
      pc.title = "Forced inner vs outer path: executed length and success";
      pc.x_label = "elbow angle psi [deg]";
      pc.y_label = "path length [m] / success x 0.5";
      writeImageAtomic((out / "strategies.png").string(), linePlot(s, pc));
    }

    // --- results.json
    nlohmann::json results;
    results["experiment"] = "elbow-angle";
    results["quick"] = o.quick;
    results["seed"] = o.seed;
    results["scenario"] = scenario_path;
    results["demos"] = demos_dir;
    for (const TransitionPoint& tp : tps) {
      results["table_I"].push_back(
          {{"demo", tp.demo},
           {"psi_deg", tp.psi_deg},
           {"distance_m", tp.found ? nlohmann::json(tp.distance_m) : nlohmann::json(nullptr)},
           {"strategy", !tp.found            ? "none"
                        : tp.distance_m >= 0 ? "inner"
                                             : "outer"}});
    }
    results["paper_table_I"] = {{"psi_deg", kPaperPsiDeg}, {"distance_m", kPaperDistanceM}};
    for (const Cell& c : cells)
      results["strategies"].push_back({{"psi_deg", c.psi},
                                       {"strategy", c.strategy},
                                       {"tally", tallyJson(c.tally)},
                                       {"outcomes", c.outcomes},
                                       {"path_length_m", c.path_len}});
    results["crossover_psi_deg"] = crossover ? nlohmann::json(*crossover) : nlohmann::json(nullptr);
    results["first_inner_success_psi_deg"] =
        first_inner ? nlohmann::json(*first_inner) : nlohmann::json(nullptr);
    results["episodes"] = lines;
    const double wall = wallClockSeconds() - t0;
    results["wall_time_s"] = wall;
    writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");

    // --- report.md
    std::string md = "# Elbow angle and strategy (Table I, Fig. 10)\n\n";
    md +=
        "Transition point: middle (by path length) of the part of each demonstration that lies "
        "in the elbow region of its progress curve, projected on the arm plane; signed distance "
        "to the elbow, positive = inner side (towards the elbow arc's centre).\n\n";
    md += "## Table I, paper\n\n";
    {
      std::vector<std::vector<std::string>> rows;
      for (std::size_t i = 0; i < kPaperPsiDeg.size(); ++i)
        rows.push_back({fixed(kPaperPsiDeg[i], 2), fixed(kPaperDistanceM[i], 3),
                        kPaperDistanceM[i] >= 0 ? "inner" : "outer"});
      md += markdownTable({"psi (deg), paper", "distance (m), paper", "strategy"}, rows);
    }
    md += "\n## Table I, ours (demonstrations in " + demos_dir + ")\n\n";
    {
      std::vector<std::vector<std::string>> rows;
      rows.reserve(tps.size());
      for (const TransitionPoint& tp : tps)
        rows.push_back({tp.demo, fixed(tp.psi_deg, 2),
                        tp.found ? fixed(tp.distance_m, 3) : "no elbow segment",
                        !tp.found            ? "-"
                        : tp.distance_m >= 0 ? "inner"
                                             : "outer"});
      md += markdownTable({"demonstration", "psi (deg)", "distance (m)", "strategy"}, rows);
    }
    md += "\n![Fig. 10, ours](fig10_paths.png)\n\n";
    md += "## Physics check: forced inner and outer paths\n\n";
    md += "Static arm, no stretch; knot paths turning the gripper by " + fixed(turn_deg, 0) +
          " deg about the progress curve to the inner or outer side before the elbow arc and back "
          "at the shoulder (the "
          "sign computed from the dressing frame of each posture), and for reference the plain "
          "path straight over the arm (no turn, \"over\"). psi above " +
          fixed(psi_cap, 0) + " deg is run at " + fixed(psi_cap, 0) +
          " deg (a straight arm has no plane). Sleeve nodes: " +
          std::to_string(base.scene.target_nodes) + ", trials per cell: " + std::to_string(trials) +
          ".\n\n";
    {
      std::vector<std::vector<std::string>> rows;
      for (double psi : psis) {
        const Cell& in = cell_of(psi, "inner");
        const Cell& ou = cell_of(psi, "outer");
        const Cell& ov = cell_of(psi, "over");
        const auto labels = [](const Cell& c) {
          std::string s;
          for (const auto& [k, v] : c.tally.labels)
            s += (s.empty() ? "" : ", ") + k + (c.tally.n > 1 ? " x" + std::to_string(v) : "");
          return s;
        };
        rows.push_back({fixed(psi, 0), labels(in), fixed(in.path_len, 3), labels(ou),
                        fixed(ou.path_len, 3), labels(ov), fixed(ov.path_len, 3)});
      }
      md += markdownTable({"psi (deg)", "inner: outcome", "inner: path (m)", "outer: outcome",
                           "outer: path (m)", "over: outcome", "over: path (m)"},
                          rows);
    }
    md += "\n![strategies](strategies.png)\n\n";
    md += "Why each path that did not succeed ended (the episode's own label detail):\n\n";
    for (const nlohmann::json& l : lines) {
      if (l["outcome"] != "success")
        md += "- " + l["name"].get<std::string>() + ": " + l["outcome"].get<std::string>() + ", " +
              l.value("detail", std::string()) + "\n";
    }
    md += "\n";
    md +=
        "Crossover angle (smallest tested psi from which the inner path succeeds at every larger "
        "tested psi): " +
        (crossover ? fixed(*crossover, 0) + " deg" : std::string("none in range")) +
        "; first psi with an inner success: " +
        (first_inner ? fixed(*first_inner, 0) + " deg" : std::string("none in range")) + ".\n\n";
    md +=
        "Paper: the demonstrators chose the outer strategy up to psi = 106 deg and the inner one "
        "from 143 deg (Table I); the paper has no physics check of the boundary.\n\n";
    md += "Wall time: " + fixed(wall, 1) + " s.\n";
    writeFileAtomic((out / "report.md").string(), md);
    std::printf("armscye-elbow-angle: crossover %s, wall %.1f s, wrote %s\n",
                crossover ? (fixed(*crossover, 0) + " deg").c_str() : "none in range", wall,
                (out / "report.md").string().c_str());
    return 0;
  });
}
