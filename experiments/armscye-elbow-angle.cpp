// armscye-elbow-angle: Table I and Fig. 10 of the paper, and the physics check it could not run.
//   1. For each demonstration: the transition point (middle of the elbow segment of the
//      demonstration's path, projected on the arm plane) and its signed distance to the elbow
//      (positive = inner side, towards the elbow arc's centre).
//   2. At psi from --psi-min to --psi-max: a forced inner and a forced outer knot path on a
//      static arm without stretch; success and executed path length of each, and the crossover
//      angle (the smallest psi from which the inner strategy succeeds at every larger psi).
// Outputs in --out: results.json, table_I.csv, strategies.csv, fig10_paths.png,
// strategies.png, report.md, episodes/<name>/{results.json,timeseries.csv}. The report's safety
// section: the peak forces on the person per elbow angle x strategy.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "controllers/dressing_coordinate.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/demonstration_csv.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/report/figures.hpp"
#include "engine/sim/dressing_scene.hpp"
#include "engine/studies/experiment_support.hpp"
#include "engine/studies/safety_report.hpp"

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
// before the elbow, hold it there past the elbow, return to the start angle at the shoulder
// joint and go on over the shoulder to end_s (controllers/README.md §5).
// The sign of the turn is computed from the dressing frame of the scene's initial posture.
struct ForcedPath {
  KnotPath knots;
  double s_he = 0.0, s_es = 0.0;
  double psi_deg = 0.0;
};

ForcedPath forcedPath(const Scenario& scenario, int side, double turn_rad, double end_s) {
  DressingSceneConfig c = scenario.scene;
  c.with_cloth = false;  // geometry only: placement and the grasp point's direction
  const std::shared_ptr<const SceneModel> model = buildSceneModel(c);
  const Eigen::Isometry3d& W_T_B = c.W_T_B_D;
  const ArmPosture P = initialPostureIn(*model, W_T_B);
  const Eigen::Vector3d x0 = W_T_B.inverse() * model->W_p_grasp0;
  const DressingCoordinateParams& params = scenario.policy.knot_params;
  const DressingFrame f = makeDressingFrame(P, params.v_hint, params.curve);
  ForcedPath out;
  out.psi_deg = f.psi / kDeg;
  const ElbowArcProgress arc = elbowArcProgress(f);
  out.s_he = arc.s_begin;
  out.s_es = arc.s_end;
  const double s_mid = arc.middle();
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
  if (end_s > 1.0) {
    out.knots.s.push_back(end_s);
    out.knots.delta_l.push_back(0.0);
    out.knots.delta_theta.push_back(0.0);
  }
  return out;
}

struct ElbowAngleConfig {
  ExperimentOptions o = {.out = "out/elbow-angle"};  ///< --out, --quick, --jobs, --trials, --seed
  /// base scenario (static arm, knot path)
  std::string scenario_path = sourceTreePath("assets/scenarios/demo_search.yaml");
  std::string demos_dir = sourceTreePath("assets/demos");  ///< demonstration CSVs (Table I)
  double psi_min_deg = 60.0;                               ///< smallest elbow angle [deg]
  double psi_max_deg = 180.0;                              ///< largest elbow angle [deg]
  double psi_step_deg = 10.0;                              ///< elbow-angle step [deg]
  /// turn of the gripper about the progress curve towards the inner / outer side [deg]
  double turn_deg = 45.0;
  /// where the forced paths end, past the shoulder joint (s = 1) [-]
  double end_s = 1.3;
  double psi_cap_deg = 179.0;  ///< largest elbow angle the twin runs (180 has no arm plane) [deg]
  EpisodeSizeOptions size = {.quick_duration_s = 9.0};  ///< --nodes
  int trials() const { return o.trialsOr(1, 1); }
};

const std::vector<std::string> kStrategies = {"inner", "outer", "over"};

// One episode's typed key, in job order.
struct Trial {
  double psi_deg = 0.0;  ///< the tested angle (the twin runs at most psi_cap_deg) [deg]
  int side = 0;          ///< +1 inner, -1 outer, 0 over
  int trial = 0;
  std::string strategy() const { return side > 0 ? "inner" : side < 0 ? "outer" : "over"; }
};

// The outcome of one (psi, strategy) cell over its trials.
struct Cell {
  double psi;
  std::string strategy;
  LabelTally tally;
  double path_len = 0.0;  // mean over trials [m]
  std::vector<std::string> outcomes;
  MeanInterval coverage;  ///< coverageMetric() over the trials that ran
};

// Strategy A against strategy B at the same psi and trial, every psi pooled.
struct StrategyPair {
  std::string a, b;
  PairedComparison cmp;
};

struct StrategyCheck {
  std::vector<double> psis;
  std::vector<Cell> cells;  ///< psi-major, strategies in kStrategies order
  std::optional<double> crossover, first_inner;
  ContinuousMetric metric = coverageMetric();
  std::vector<StrategyPair> paired;  ///< inner vs outer, inner vs over, outer vs over
  const Cell& cell(double psi, const std::string& strategy) const {
    for (const Cell& c : cells)
      if (c.psi == psi && c.strategy == strategy)
        return c;
    throw std::logic_error("no cell");
  }
};

void addOptions(CLI::App& app, ElbowAngleConfig& c) {
  addExperimentOptions(app, c.o);
  app.add_option("--scenario", c.scenario_path, "base scenario (static arm, knot path)")
      ->capture_default_str();
  app.add_option("--demos", c.demos_dir, "demonstration CSV folder (Table I)")
      ->capture_default_str();
  app.add_option("--psi-min", c.psi_min_deg, "smallest elbow angle [deg]")->capture_default_str();
  app.add_option("--psi-max", c.psi_max_deg, "largest elbow angle [deg]")->capture_default_str();
  app.add_option("--psi-step", c.psi_step_deg, "elbow-angle step [deg]")->capture_default_str();
  app.add_option("--turn-deg", c.turn_deg,
                 "turn of the gripper about the progress curve towards the inner / outer side; "
                 "at 90 deg the Panda's fingers reach the arm")
      ->capture_default_str();
  app.add_option("--end-s", c.end_s,
                 "progress where the forced paths end (1: the shoulder joint; past it, over "
                 "the shoulder)")
      ->check(CLI::Range(1.0, 1.5))
      ->capture_default_str();
  app.add_option("--psi-cap", c.psi_cap_deg,
                 "largest elbow angle the twin runs (180 has no arm plane)")
      ->capture_default_str();
  addEpisodeSizeOptions(app, c.size, false);
}

void validate(const ElbowAngleConfig& c) {
  validateExperimentOptions(c.o);
  if (c.o.quick)
    std::printf("armscye-elbow-angle: %s\n", quickNotice(c.o).c_str());
  if (!(c.psi_cap_deg >= 30.0 && c.psi_cap_deg <= 179.0))
    throw InputError("--psi-cap: expected 30 to 179 deg");
  if (!(c.turn_deg > 0.0 && c.turn_deg <= 120.0))
    throw InputError("--turn-deg: expected (0, 120] deg");
  if (!(c.psi_step_deg > 0.0) || !(c.psi_min_deg >= 30.0) || !(c.psi_max_deg <= 180.0) ||
      c.psi_min_deg > c.psi_max_deg)
    throw InputError("--psi-min/--psi-max/--psi-step: need 30 <= min <= max <= 180, step > 0");
}

std::vector<Demonstration> readDemos(const std::string& dir) {
  try {
    return readDemonstrationDir(dir);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(dir + ": " + e.what());
  }
}

// Table I: the demonstrations' transition points, by psi.
std::vector<TransitionPoint> tableI(const std::vector<Demonstration>& demos,
                                    const DressingCurveConfig& curve) {
  std::vector<TransitionPoint> tps;
  tps.reserve(demos.size());
  for (const Demonstration& d : demos)
    tps.push_back(transitionPoint(d, curve));
  std::sort(tps.begin(), tps.end(), [](const TransitionPoint& a, const TransitionPoint& b) {
    return a.psi_deg < b.psi_deg;
  });
  return tps;
}

std::vector<double> psiGrid(const ElbowAngleConfig& c) {
  std::vector<double> psis;
  for (double p = c.psi_min_deg; p <= c.psi_max_deg + 1e-9; p += c.psi_step_deg)
    psis.push_back(p);
  if (c.o.quick && psis.size() > 3)
    psis = {psis.front(), psis[psis.size() / 2], psis.back()};
  return psis;
}

std::vector<Trial> makeTrials(const std::vector<double>& psis, int trials) {
  std::vector<Trial> out;
  for (double psi : psis)
    for (int side : {+1, -1, 0})
      for (int trial = 0; trial < trials; ++trial)
        out.push_back({psi, side, trial});
  return out;
}

EpisodeJob makeJob(const ElbowAngleConfig& c, const Scenario& base, const Trial& t) {
  EpisodeJob job;
  job.scenario = base;
  // psi = 180 deg has no arm plane; the twin runs it at 179 deg
  const double psi_run = std::min(t.psi_deg, c.psi_cap_deg);
  job.scenario.scene.elbow_angle = psi_run * kDeg;
  if (t.trial > 0) {
    PerturbationConfig pc;  // repetitions: calibration and friction only, psi unchanged
    pc.elbow_angle_deg = 0.0;
    pc.upper_arm_yaw_deg = 0.0;
    applyPerturbation(job.scenario, drawPerturbation(pc, c.o.seed, t.trial));
  }
  ForcedPath fp;
  try {
    fp = forcedPath(job.scenario, t.side, c.turn_deg * kDeg, c.end_s);
  } catch (const std::exception& e) {
    throw InputError(c.scenario_path + ": psi " + fixed(t.psi_deg, 0) + " deg: " + e.what());
  }
  job.scenario.policy.type = PolicyType::knot_path;
  job.scenario.policy.knots = fp.knots;
  job.scenario.policy.knot_params.s_target = c.end_s;
  const std::string strategy = t.strategy();
  job.name = "psi" + fixed(t.psi_deg, 0) + "_" + strategy +
             (c.trials() > 1 ? "_t" + std::to_string(t.trial) : "");
  const std::vector<double>& turn = fp.knots.delta_theta;
  job.params = {{"psi_deg", t.psi_deg},
                {"psi_run_deg", psi_run},
                {"strategy", strategy},
                {"trial", t.trial},
                {"knots_s", fp.knots.s},
                {"end_s", c.end_s},
                {"knots_delta_theta_deg",
                 std::vector<double>{0.0, turn[1] / kDeg, turn[2] / kDeg, turn[3] / kDeg, 0.0}}};
  return job;
}

// The strategies compared on the same (psi, trial): each pair of them, every psi pooled.
std::vector<StrategyPair> pairStrategies(const std::vector<Trial>& trials,
                                         const std::vector<EpisodeSummary>& summaries,
                                         const ContinuousMetric& metric) {
  std::vector<StrategyPair> pairs;
  const std::vector<std::pair<std::string, std::string>> which = {
      {"inner", "outer"}, {"inner", "over"}, {"outer", "over"}};
  for (const auto& [a, b] : which) {
    TrialPairs tp;
    for (std::size_t i = 0; i < trials.size(); ++i) {
      if (trials[i].strategy() != a)
        continue;
      for (std::size_t j = 0; j < trials.size(); ++j)
        if (trials[j].strategy() == b && trials[j].psi_deg == trials[i].psi_deg &&
            trials[j].trial == trials[i].trial) {
          tp.emplace_back(i, j);
          break;
        }
    }
    pairs.push_back({a, b, comparePairs(summaries, tp, metric)});
  }
  return pairs;
}

// Per (psi, strategy): tally, mean executed path, and the crossover angles.
StrategyCheck analyse(const std::vector<double>& psis, const std::vector<Trial>& trials,
                      const std::vector<EpisodeSummary>& summaries) {
  StrategyCheck check;
  check.psis = psis;
  for (double psi : psis) {
    for (const std::string& strategy : kStrategies) {
      Cell c{psi, strategy, {}, 0.0, {}, {}};
      std::vector<std::size_t> mine;
      for (std::size_t i = 0; i < trials.size(); ++i)
        if (std::abs(trials[i].psi_deg - psi) < 1e-9 && trials[i].strategy() == strategy)
          mine.push_back(i);
      for (std::size_t i : mine) {
        c.outcomes.push_back(summaries[i].outcome);
        if (summaries[i].run)
          c.path_len += summaries[i].metrics().path_length_m / static_cast<double>(mine.size());
      }
      c.tally = tallyLabels(c.outcomes);
      c.coverage = metricMeanInterval(metricValuesIf(summaries, check.metric, [&](std::size_t i) {
        return std::find(mine.begin(), mine.end(), i) != mine.end();
      }));
      check.cells.push_back(c);
    }
  }
  // crossover: smallest psi from which inner succeeds at every larger tested psi
  for (auto it = psis.rbegin(); it != psis.rend(); ++it) {
    const Cell& c = check.cell(*it, "inner");
    if (c.tally.successes == c.tally.n && c.tally.n > 0)
      check.crossover = *it;
    else
      break;
  }
  for (double psi : psis) {
    if (check.cell(psi, "inner").tally.successes > 0) {
      check.first_inner = psi;
      break;
    }
  }
  check.paired = pairStrategies(trials, summaries, check.metric);
  return check;
}

void writeCsvs(const std::filesystem::path& out, const std::vector<TransitionPoint>& tps,
               const StrategyCheck& check) {
  // Names, not codes: no elbow segment is an empty distance, the strategy is its name.
  std::vector<std::vector<std::string>> t1rows;
  t1rows.reserve(tps.size());
  for (const TransitionPoint& tp : tps) {
    const bool found = tp.found && std::isfinite(tp.distance_m);
    t1rows.push_back(
        {csvNumber(tp.psi_deg), found ? csvNumber(tp.distance_m) : "", found ? "true" : "false"});
  }
  writeTextCsvAtomic((out / "table_I.csv").string(), {"psi_deg", "distance_m", "found"}, t1rows);
  std::vector<std::vector<std::string>> srows;
  srows.reserve(check.cells.size());
  for (const Cell& c : check.cells)
    srows.push_back({csvNumber(c.psi), c.strategy, std::to_string(c.tally.n),
                     std::to_string(c.tally.successes), csvNumber(c.path_len)});
  writeTextCsvAtomic((out / "strategies.csv").string(),
                     {"psi_deg", "strategy", "trials", "successes", "path_length_m"}, srows);
}

// Fig. 10: demonstrations on the arm plane, aligned at the elbow. Colour: the demonstration;
// line style: the arm or the gripper's path; a cross: the transition point.
void writeFig10(const std::filesystem::path& out, const std::vector<Demonstration>& demos,
                const DressingCurveConfig& curve, const std::string& stamp) {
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
    arm.label = "psi " + fixed(f.psi / kDeg, 1) + " deg";
    for (const Eigen::Vector3d& x : demos[i].x) {
      const Eigen::Vector2d q = pf(x);
      path.x.push_back(q.x());
      path.y.push_back(q.y());
    }
    path.colour = col;
    path.line = LineStyle::dashed;
    series.push_back(arm);
    series.push_back(path);
    const TransitionPoint tp = transitionPoint(demos[i], curve);
    if (tp.found) {
      const Eigen::Vector2d q = pf(tp.x_arm);
      points.push_back({fixed(tp.distance_m, 3), q.x(), q.y(), col, Marker::cross, 9});
    }
  }
  if (series.empty())
    return;
  PlotConfig pc;
  pc.title = "Fig. 10 (ours): demonstrations on the arm plane, transition points";
  pc.stamp = stamp;
  pc.x_label = "along elbow->shoulder [m]";
  pc.y_label = "towards the inner side [m]";
  pc.legend_position = LegendPosition::outside_right;
  pc.legend_extra = {{"arm: hand-elbow-shoulder", {70, 70, 70}, LineStyle::solid},
                     {"gripper path", {70, 70, 70}, LineStyle::dashed},
                     {"transition point", {70, 70, 70}, LineStyle::none, Marker::cross}};
  pc.caption =
      "Each demonstration (colour: its elbow angle psi) on its arm plane, the elbow at "
      "the origin. Numbers: the transition point's signed distance from the elbow [m] "
      "(+ the inner side, - the outer side).";
  writeImageAtomic((out / "fig10_paths.png").string(), pathPlot(series, points, pc));
}

// Path length and success rate per strategy and psi, one panel each; the three strategies'
// markers are dodged so that none hides another.
// `psi_step_deg`: the grid's spacing; points farther apart (a psi not run, or --quick's three
// angles) are not joined by a line.
void writeStrategiesFigure(const std::filesystem::path& out, const StrategyCheck& check,
                           double psi_step_deg, const std::string& stamp) {
  const std::vector<Marker> markers = {Marker::triangle, Marker::square, Marker::circle};
  std::vector<Series> length, rate;
  int trials = 0;
  for (std::size_t k = 0; k < kStrategies.size(); ++k) {
    Series l, r;
    l.label = r.label = kStrategies[k];
    l.colour = r.colour = paletteColour(k);
    l.marker = r.marker = markers[k];
    l.x_offset_px = r.x_offset_px = 9 * (static_cast<int>(k) - 1);
    r.line = LineStyle::dotted;
    // A gap ends the line: a new segment (unlabelled) starts after it, so no line is drawn
    // across angles that were not run.
    const auto flush = [&]() {
      if (l.x.empty())
        return;
      length.push_back(l);
      rate.push_back(r);
      l.x.clear(), l.y.clear(), r.x.clear(), r.y.clear();
      l.label.clear(), r.label.clear();
    };
    for (double psi : check.psis) {
      const Cell& c = check.cell(psi, kStrategies[k]);
      if (!l.x.empty() && psi - l.x.back() > 1.5 * psi_step_deg)
        flush();
      if (c.tally.n == 0) {
        flush();
        continue;
      }
      trials = std::max(trials, static_cast<int>(c.tally.n));
      l.x.push_back(psi);
      l.y.push_back(c.path_len);
      r.x.push_back(psi);
      r.y.push_back(c.tally.rate());
    }
    flush();
  }
  if (length.empty())
    return;
  PanelPlotConfig pc;
  pc.plot.height_px = 820;
  pc.plot.title = "Forced inner, outer and over paths: executed length and success";
  pc.plot.stamp = stamp;
  pc.plot.x_label = "elbow angle psi [deg]";
  pc.plot.caption = "Each strategy forced at every tested psi (" + std::to_string(trials) +
                    " trial(s) per point). Top: mean executed gripper path length; bottom: "
                    "fraction of trials labelled success. Markers dodged sideways where they "
                    "share a psi.";
  pc.plot.x_range = std::make_pair(check.psis.front() - 5.0, check.psis.back() + 5.0);
  std::vector<Panel> panels = {{length, "path length [m]", {}, {}},
                               {rate, "success rate [-]", std::make_pair(-0.08, 1.08), {}}};
  writeImageAtomic((out / "strategies.png").string(), panelPlot(panels, pc));
}

std::string strategyOf(const TransitionPoint& tp, const char* none) {
  return !tp.found ? none : tp.distance_m >= 0 ? "inner" : "outer";
}

nlohmann::json optionalJson(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json resultsJson(const ElbowAngleConfig& c, const std::vector<TransitionPoint>& tps,
                           const StrategyCheck& check,
                           const std::vector<EpisodeSummary>& summaries) {
  nlohmann::json results;
  results["experiment"] = "elbow-angle";
  results["quick"] = c.o.quick;
  results["seed"] = c.o.seed;
  results["scenario"] = c.scenario_path;
  results["demos"] = c.demos_dir;
  for (const TransitionPoint& tp : tps)
    results["table_I"].push_back(
        {{"demo", tp.demo},
         {"psi_deg", tp.psi_deg},
         {"distance_m", tp.found ? nlohmann::json(tp.distance_m) : nlohmann::json(nullptr)},
         {"strategy", strategyOf(tp, "none")}});
  results["paper_table_I"] = {{"psi_deg", kPaperPsiDeg}, {"distance_m", kPaperDistanceM}};
  for (const Cell& cell : check.cells)
    results["strategies"].push_back({{"psi_deg", cell.psi},
                                     {"strategy", cell.strategy},
                                     {"tally", tallyJson(cell.tally)},
                                     {"outcomes", cell.outcomes},
                                     {"path_length_m", cell.path_len},
                                     {"coverage", meanIntervalJson(cell.coverage)}});
  results["coverage_metric"] = check.metric.name;
  for (const StrategyPair& p : check.paired)
    results["paired_strategies"].push_back(
        {{"a", p.a}, {"b", p.b}, {"statistics", pairedComparisonJson(p.cmp)}});
  results["crossover_psi_deg"] = optionalJson(check.crossover);
  results["first_inner_success_psi_deg"] = optionalJson(check.first_inner);
  results["episodes"] = toJson(summaries);
  return results;
}

std::string tableIMarkdown(const ElbowAngleConfig& c, const std::vector<TransitionPoint>& tps) {
  std::string md = "# Elbow angle and strategy (Table I, Fig. 10)\n\n";
  if (c.o.quick)
    md += "**" + quickNotice(c.o) + "**\n\n";
  md +=
      "Transition point: middle (by path length) of the part of each demonstration that lies "
      "in the elbow region of its progress curve, projected on the arm plane; signed distance "
      "to the elbow, positive = inner side (towards the elbow arc's centre).\n\n";
  md += "## Table I, paper\n\n";
  std::vector<std::vector<std::string>> paper;
  for (std::size_t i = 0; i < kPaperPsiDeg.size(); ++i)
    paper.push_back({fixed(kPaperPsiDeg[i], 2), fixed(kPaperDistanceM[i], 3),
                     kPaperDistanceM[i] >= 0 ? "inner" : "outer"});
  md += markdownTable({"psi (deg), paper", "distance (m), paper", "strategy"}, paper);
  md += "\n## Table I, ours (demonstrations in " + c.demos_dir + ")\n\n";
  std::vector<std::vector<std::string>> ours;
  ours.reserve(tps.size());
  for (const TransitionPoint& tp : tps)
    ours.push_back({tp.demo, fixed(tp.psi_deg, 2),
                    tp.found ? fixed(tp.distance_m, 3) : "no elbow segment", strategyOf(tp, "-")});
  md += markdownTable({"demonstration", "psi (deg)", "distance (m)", "strategy"}, ours);
  md += "\n![Fig. 10, ours](fig10_paths.png)\n\n";
  return md;
}

std::string strategyTableMarkdown(const StrategyCheck& check) {
  const auto labels = [](const Cell& c) {
    std::string s;
    for (const auto& [k, v] : c.tally.labels)
      s += (s.empty() ? "" : ", ") + k + (c.tally.n > 1 ? " x" + std::to_string(v) : "");
    return s;
  };
  std::vector<std::vector<std::string>> rows;
  for (double psi : check.psis) {
    const Cell& in = check.cell(psi, "inner");
    const Cell& ou = check.cell(psi, "outer");
    const Cell& ov = check.cell(psi, "over");
    rows.push_back({fixed(psi, 0), labels(in), fixed(in.path_len, 3), meanIntervalText(in.coverage),
                    labels(ou), fixed(ou.path_len, 3), meanIntervalText(ou.coverage), labels(ov),
                    fixed(ov.path_len, 3), meanIntervalText(ov.coverage)});
  }
  const std::string m = check.metric.name;
  return markdownTable(
      {"psi (deg)", "inner: outcome", "inner: path (m)", "inner: " + m, "outer: outcome",
       "outer: path (m)", "outer: " + m, "over: outcome", "over: path (m)", "over: " + m},
      rows);
}

std::string pairedStrategiesMarkdown(const StrategyCheck& check) {
  std::vector<std::string> h = {"A vs B"};
  const std::vector<std::string> ph = pairedComparisonHeader("A", "B");
  h.insert(h.end(), ph.begin(), ph.end());
  std::vector<std::vector<std::string>> rows;
  for (const StrategyPair& p : check.paired) {
    std::vector<std::string> row = {p.a + " vs " + p.b};
    const std::vector<std::string> cells = pairedComparisonCells(p.cmp);
    row.insert(row.end(), cells.begin(), cells.end());
    rows.push_back(row);
  }
  const std::string intro =
      "Strategies compared on the same (psi, trial), every psi pooled (McNemar exact on the "
      "success flags; Wilcoxon signed-rank and the mean difference with its t 95% interval on ";
  return intro + check.metric.name + "):\n\n" + markdownTable(h, rows);
}

std::string crossoverText(const std::optional<double>& psi) {
  return psi ? fixed(*psi, 0) + " deg" : std::string("none in range");
}

std::string physicsMarkdown(const ElbowAngleConfig& c, int nodes, const StrategyCheck& check,
                            const std::vector<EpisodeSummary>& summaries) {
  std::string md = "## Physics check: forced inner and outer paths\n\n";
  md += "Static arm, no stretch; knot paths turning the gripper by " + fixed(c.turn_deg, 0) +
        " deg about the progress curve to the inner or outer side before the elbow arc and back "
        "at the shoulder (the "
        "sign computed from the dressing frame of each posture), and for reference the plain "
        "path straight over the arm (no turn, \"over\"). psi above " +
        fixed(c.psi_cap_deg, 0) + " deg is run at " + fixed(c.psi_cap_deg, 0) +
        " deg (a straight arm has no plane). Sleeve nodes: " + std::to_string(nodes) +
        ", trials per cell: " + std::to_string(c.trials()) + ".\n\n";
  md += strategyTableMarkdown(check);
  md += "\n" + pairedStrategiesMarkdown(check);
  md += "\n![strategies](strategies.png)\n\n";
  md += "Why each path that did not succeed ended (the episode's own label detail):\n\n";
  for (const EpisodeSummary& s : summaries)
    if (s.outcome != "success")
      md += "- " + s.name + ": " + s.outcome + ", " + s.detail + "\n";
  md += "\n";
  md +=
      "Crossover angle (smallest tested psi from which the inner path succeeds at every larger "
      "tested psi): " +
      crossoverText(check.crossover) +
      "; first psi with an inner success: " + crossoverText(check.first_inner) + ".\n\n";
  md +=
      "Paper: the demonstrators chose the outer strategy up to psi = 106 deg and the inner one "
      "from 143 deg (Table I); the paper has no physics check of the boundary.\n\n";
  return md;
}

// The safety section's conditions: elbow angle x strategy.
const std::vector<std::string> kSafetyColumns = {"psi_deg", "strategy"};
std::vector<SafetyRow> safetyRows(const std::vector<Trial>& trials,
                                  const std::vector<EpisodeSummary>& summaries,
                                  const SafetyThresholds& thresholds) {
  return safetyByCondition(summaries, thresholds, [&](std::size_t i) {
    return std::vector<std::string>{fixed(trials[i].psi_deg, 0), trials[i].strategy()};
  });
}

int run(const ElbowAngleConfig& c) {
  validate(c);
  const double t0 = wallClockSeconds();
  const std::filesystem::path out(c.o.out);
  // Table I from the demonstrations
  const std::vector<Demonstration> demos = readDemos(c.demos_dir);
  Scenario base = loadScenario(c.scenario_path, {"knot-path", std::nullopt});
  const DressingCurveConfig curve = base.policy.knot_params.curve;
  const std::vector<TransitionPoint> tps = tableI(demos, curve);
  // physics check: forced inner and outer paths
  const std::vector<double> psis = psiGrid(c);
  applyEpisodeSizeOptions(c.size, c.o.quick, base);
  clearOwnOutputs(c.o.out, {"results.json", "report.md", "table_I.csv", "strategies.csv",
                            "fig10_paths.png", "strategies.png", "episodes/"});
  std::filesystem::create_directories(c.o.out);
  base.scene.behaviour.mode = HumanMode::static_arm;
  base.controller.stretch_enabled = false;
  const std::vector<Trial> trials = makeTrials(psis, c.trials());
  std::vector<EpisodeJob> jobs;
  jobs.reserve(trials.size());
  for (const Trial& t : trials)
    jobs.push_back(makeJob(c, base, t));
  std::printf("armscye-elbow-angle: %zu demonstrations, %zu episodes\n", demos.size(), jobs.size());
  EpisodeRunConfig rc;
  rc.workers = c.o.jobs;
  rc.episodes_dir = (out / "episodes").string();
  const std::vector<EpisodeSummary> summaries = runEpisodes(jobs, rc);

  const StrategyCheck check = analyse(psis, trials, summaries);
  writeCsvs(out, tps, check);
  writeFig10(out, demos, curve, quickStamp(c.o));
  writeStrategiesFigure(out, check, c.psi_step_deg, quickStamp(c.o));
  nlohmann::json results = resultsJson(c, tps, check, summaries);
  const std::vector<SafetyRow> safety = safetyRows(trials, summaries, base.safety);
  results["safety"] = safetyJson(kSafetyColumns, safety, base.safety);
  const double wall = wallClockSeconds() - t0;
  results["wall_time_s"] = wall;
  writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");
  const std::string md =
      tableIMarkdown(c, tps) + physicsMarkdown(c, base.scene.target_nodes, check, summaries) +
      "## Physics check: peak forces on the person\n\n" + safetyNote(base.safety) +
      markdownTable(safetyTableHeader(kSafetyColumns, base.safety), safetyTableRows(safety)) +
      "\nWall time: " + fixed(wall, 1) + " s.\n";
  writeFileAtomic((out / "report.md").string(), md);
  std::printf("armscye-elbow-angle: crossover %s, wall %.1f s, wrote %s\n",
              crossoverText(check.crossover).c_str(), wall, (out / "report.md").string().c_str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Table I / Fig. 10: elbow angle vs inner and outer strategy", "armscye-elbow-angle");
  ElbowAngleConfig c;
  addOptions(app, c);
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
