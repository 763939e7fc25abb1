// armscye-posture: Table II and Fig. 11 of the paper in the twin. From each starting pose
// (elbow angle, upper-arm pitch) the interactive robot stretches the compliant arm with the
// optimal stretch controller while the dressing robot holds still (no sleeve: the stretch is the
// experiment). The measured hand (robot I's TCP through the calibration, exactly what the
// estimator sees) and the true posture are recorded at 1 kHz. Q is fitted (17)-(19) on the true
// joint angles of the first pose's stretch; the estimator is then replayed on the other poses'
// measured hands with the fitted Q, the paper's Q (19) and identity, and its elbow error is
// compared with the paper's four cases and the RNN baselines.
// Outputs in --out: results.json, table_II.csv, case<k>.csv, fig11_case<k>.png,
// fig11_errors.png, report.md, stretch<k>.csv (each stretch as a posture CSV).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/bimanual_controller.hpp"
#include "controllers/posture_estimator.hpp"
#include "engine/batch/process_pool.hpp"
#include "engine/episode/scheme_setup.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/posture_csv.hpp"
#include "engine/report/figures.hpp"
#include "engine/sim/dressing_scene.hpp"
#include "engine/studies/experiment_support.hpp"

namespace {

using namespace armscye;
constexpr double kDeg = M_PI / 180.0;

// The paper's Table II (controllers/README.md §8).
const std::vector<double> kPaperMaxMm = {28, 26, 32, 28};
const std::vector<double> kPaperAvgMm = {17, 14, 23, 15};
constexpr double kRnnPosMaxMm = 44, kRnnPosAvgMm = 41, kRnnFeatMaxMm = 25, kRnnFeatAvgMm = 24;

struct PostureConfig {
  ExperimentOptions o = {.out = "out/posture"};  ///< --out, --quick, --jobs, --trials (poses)
  /// base scenario (arm, robots, stretch gains)
  std::string scenario_path = sourceTreePath("assets/scenarios/default.yaml");
  double duration_s = 0.0;  ///< stretch duration [s]; 0 = 4 (quick: 2)
};

struct Pose {
  double psi_deg;
  double pitch_deg;
};

// One 1 kHz sample of a stretch, in D's base frame.
struct StretchSample {
  double t_s = 0.0;
  Eigen::Vector3d hand = Eigen::Vector3d::Zero();  ///< measured hand (I's TCP, calibrated) [m]
  ArmPosture truth;                                ///< true posture [m]
  Eigen::Vector3d p_e_online = Eigen::Vector3d::Zero();  ///< the in-loop estimate [m]
};

// What a stretch's child sends back.
struct StretchRun {
  std::optional<std::string> setup_failure;  ///< the scene could not be built
  bool failed = false;                       ///< the scene failed on the way
  std::string failure;
  ArmPosture initial_D;  ///< the estimator's initial posture
  Eigen::Isometry3d W_T_B_D = Eigen::Isometry3d::Identity();
  std::vector<StretchSample> record;
};

// One pose's stretch as the analysis sees it.
struct Case {
  Pose pose;
  std::string status = "ok";
  std::vector<StretchSample> rec;
  ArmPosture initial;
  Eigen::Isometry3d W_T_B = Eigen::Isometry3d::Identity();
  double psi_end_deg = 0.0;
};

struct Replay {
  double max_m = 0.0, avg_m = 0.0;
  std::vector<Eigen::Vector3d> p_e;  // estimate, D frame
};

// A sample of a case's Fig. 11 track (every 10th), world frame.
struct TrackPoint {
  double t_s;
  Eigen::Vector3d W_true, W_est;
  double error_mm;
};

// An evaluated case (k >= 1): the replays with the fitted, the paper's and the identity Q.
struct CaseEval {
  Replay fit, paper, ident;
  double online_vs_replay_m = 0.0;  ///< online estimate vs the paper-Q replay: an oracle
  std::vector<TrackPoint> track;
};

std::vector<double> vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d vec3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// The child -> parent line; a sample is one array of 16 numbers (t, hand, p_s, p_e, p_h,
// online p_e), packed and unpacked only here.
std::vector<double> packSample(const StretchSample& s) {
  return {s.t_s,           s.hand.x(),       s.hand.y(),       s.hand.z(),
          s.truth.p_s.x(), s.truth.p_s.y(),  s.truth.p_s.z(),  s.truth.p_e.x(),
          s.truth.p_e.y(), s.truth.p_e.z(),  s.truth.p_h.x(),  s.truth.p_h.y(),
          s.truth.p_h.z(), s.p_e_online.x(), s.p_e_online.y(), s.p_e_online.z()};
}
StretchSample unpackSample(const std::vector<double>& v) {
  if (v.size() != 16)
    throw std::runtime_error("stretch sample: expected 16 numbers");
  StretchSample s;
  s.t_s = v[0];
  s.hand = Eigen::Vector3d(v[1], v[2], v[3]);
  s.truth.p_s = Eigen::Vector3d(v[4], v[5], v[6]);
  s.truth.p_e = Eigen::Vector3d(v[7], v[8], v[9]);
  s.truth.p_h = Eigen::Vector3d(v[10], v[11], v[12]);
  s.p_e_online = Eigen::Vector3d(v[13], v[14], v[15]);
  return s;
}

nlohmann::json toJson(const StretchRun& r) {
  if (r.setup_failure)
    return {{"setup_failure", *r.setup_failure}};
  std::vector<std::vector<double>> rec;
  rec.reserve(r.record.size());
  for (const StretchSample& s : r.record)
    rec.push_back(packSample(s));
  const Eigen::Matrix4d& T = r.W_T_B_D.matrix();
  return {{"initial_D", {vec(r.initial_D.p_s), vec(r.initial_D.p_e), vec(r.initial_D.p_h)}},
          {"W_T_B_D", std::vector<double>(T.data(), T.data() + 16)},
          {"failed", r.failed},
          {"failure", r.failure},
          {"record", rec}};
}

StretchRun stretchRunFromJson(const nlohmann::json& j) {
  StretchRun r;
  if (j.contains("setup_failure")) {
    r.setup_failure = j.at("setup_failure").get<std::string>();
    return r;
  }
  r.failed = j.at("failed").get<bool>();
  r.failure = j.at("failure").get<std::string>();
  const nlohmann::json& init = j.at("initial_D");
  r.initial_D = {vec3(init.at(0)), vec3(init.at(1)), vec3(init.at(2))};
  const std::vector<double> m = j.at("W_T_B_D").get<std::vector<double>>();
  r.W_T_B_D.matrix() = Eigen::Map<const Eigen::Matrix4d>(m.data());
  for (const nlohmann::json& row : j.at("record"))
    r.record.push_back(unpackSample(row.get<std::vector<double>>()));
  return r;
}

// One stretch in the twin (runs in a child), recorded at 1 kHz.
StretchRun stretch(const Scenario& base, const Pose& pose, double duration_s) {
  DressingSceneConfig c = base.scene;
  c.with_cloth = false;
  c.elbow_angle = pose.psi_deg * kDeg;
  c.upper_arm_pitch = pose.pitch_deg * kDeg;
  c.behaviour.mode = HumanMode::compliant;
  StretchRun run;
  DressingScene scene(c);
  BimanualConfig bc = makeDressingSchemeConfig(base, scene.model()).bimanual;
  bc.stretch_enabled = true;
  BimanualController ctrl(bc, scene.initialPostureD(), scene.stateI());
  ctrl.setDressingTarget(toCartesianTarget(scene.stateD()));  // D holds still
  run.W_T_B_D = c.W_T_B_D;
  run.initial_D = scene.initialPostureD();
  const long long n = std::llround(duration_s / c.dt);
  for (long long i = 0; i < n && !scene.failed(); ++i) {
    run.record.push_back({scene.time(), handInDressingFrame(bc.calibration, scene.stateI().O_T_EE),
                          scene.groundTruthIn(run.W_T_B_D), ctrl.estimator().posture.p_e});
    scene.tick([&](const RobotState& state_I, const RobotState& state_D, double h) {
      const BimanualCommand cmd = ctrl.update(state_I, state_D, h);
      return SceneCommand{cmd.tau_I, cmd.tau_D};
    });
  }
  run.failed = scene.failed();
  run.failure = scene.failureReason();
  return run;
}

std::string stretchJob(const Scenario& base, const Pose& pose, double duration_s) {
  try {
    return toJson(stretch(base, pose, duration_s)).dump();
  } catch (const std::exception& e) {
    StretchRun failed;
    failed.setup_failure = e.what();
    return toJson(failed).dump();
  }
}

// The estimator replayed on the measured hands with weights Q.
Replay replay(const ArmModel& model, const ArmPosture& initial,
              const std::vector<StretchSample>& rec, const Eigen::Vector4d& Q) {
  EstimatorConfig ec;
  ec.Q_diag = Q;
  EstimatorState st = initEstimator(model, initial);
  Replay r;
  for (const StretchSample& s : rec) {
    // the controller estimates in the tick after sensing sample i, so sample i's estimate is
    // the state before the i-th update (the same alignment as the online record)
    const double e = (st.posture.p_e - s.truth.p_e).norm();
    r.max_m = std::max(r.max_m, e);
    r.avg_m += e / static_cast<double>(rec.size());
    r.p_e.push_back(st.posture.p_e);
    estimateStep(model, ec, st, s.hand);
  }
  return r;
}

void addOptions(CLI::App& app, PostureConfig& c) {
  addExperimentOptions(app, c.o);
  app.add_option("--scenario", c.scenario_path, "base scenario (arm, robots, stretch gains)")
      ->capture_default_str();
  app.add_option("--duration", c.duration_s, "stretch duration [s]; 0 = 4 (quick: 2)");
}

// Case 0 fits Q; the others are evaluated (--trials adds poses beyond the first six).
std::vector<Pose> makePoses(const PostureConfig& c) {
  std::vector<Pose> poses = {{100, 0}, {80, 0}, {90, 10}, {110, -10}, {120, 5}, {70, 0}};
  const int extra = c.o.trials > 6 ? c.o.trials - 6 : 0;
  for (int k = 0; k < extra; ++k)
    poses.push_back({75.0 + 7.0 * (k % 8), -10.0 + 5.0 * (k % 5)});
  return poses;
}

Case parseCase(const Pose& pose, const std::optional<std::string>& raw) {
  Case c;
  c.pose = pose;
  StretchRun run;
  try {
    run = stretchRunFromJson(nlohmann::json::parse(raw.value()));
  } catch (const std::exception&) {
    c.status = kCrashedLabel;
    return c;
  }
  if (run.setup_failure) {
    c.status = std::string(kSetupFailureLabel) + ": " + *run.setup_failure;
  } else if (run.record.size() < 2) {
    c.status = "no samples";
  } else {
    if (run.failed)
      c.status = "scene failed: " + run.failure;
    c.rec = std::move(run.record);
    c.initial = run.initial_D;
    c.W_T_B = run.W_T_B_D;
    c.psi_end_deg = elbowAngle(c.rec.back().truth) / kDeg;
  }
  return c;
}

// Q from the first stretch's true angles, at 100 Hz (a motion-capture rate).
Eigen::Vector4d fitQFromCase(const Case& c, const Eigen::Vector3d& hint) {
  const ArmModel fit_model = makeArmModel(c.initial, hint);
  std::vector<ArmPosture> fit_postures;
  for (std::size_t i = 0; i < c.rec.size(); i += 10)
    fit_postures.push_back(c.rec[i].truth);
  return fitQ(anglesOf(fit_model, fit_postures));
}

CaseEval evaluateCase(const Case& c, const Eigen::Vector3d& hint, const Eigen::Vector4d& Q_fit) {
  const ArmModel model = makeArmModel(c.initial, hint);
  CaseEval ev;
  ev.fit = replay(model, c.initial, c.rec, Q_fit);
  ev.paper = replay(model, c.initial, c.rec, EstimatorConfig{}.Q_diag);
  ev.ident = replay(model, c.initial, c.rec, Eigen::Vector4d::Ones());
  for (std::size_t i = 0; i < c.rec.size(); ++i) {
    const StretchSample& s = c.rec[i];
    ev.online_vs_replay_m =
        std::max(ev.online_vs_replay_m, (s.p_e_online - ev.paper.p_e[i]).norm());
    const Eigen::Vector3d W_true = c.W_T_B * s.truth.p_e;
    const Eigen::Vector3d W_est = c.W_T_B * ev.fit.p_e[i];
    const double e = (W_true - W_est).norm();
    if (i % 10 == 0)
      ev.track.push_back({s.t_s, W_true, W_est, e * 1e3});
  }
  return ev;
}

void writeTrackCsv(const std::string& path, const std::vector<TrackPoint>& track) {
  std::vector<std::vector<double>> rows;
  rows.reserve(track.size());
  for (const TrackPoint& p : track)
    rows.push_back({p.t_s, p.W_true.x(), p.W_true.y(), p.W_true.z(), p.W_est.x(), p.W_est.y(),
                    p.W_est.z(), p.error_mm});
  writeCsvAtomic(path,
                 {"t", "true_elbow_x", "true_elbow_y", "true_elbow_z", "est_elbow_x", "est_elbow_y",
                  "est_elbow_z", "error_mm"},
                 rows);
}

// A case's stretch as a posture CSV (world frame, every 10 ms): the true shoulder, elbow and
// hand, the format armscye-estimate reads (assets/stretches/ ships one).
void writeStretchCsv(const std::string& path, const Case& c) {
  PostureSequence seq;
  for (std::size_t i = 0; i < c.rec.size(); i += 10) {
    const ArmPosture& p = c.rec[i].truth;
    seq.t.push_back(c.rec[i].t_s);
    seq.postures.push_back({c.W_T_B * p.p_s, c.W_T_B * p.p_e, c.W_T_B * p.p_h});
  }
  writePostureCsv(path, seq);
}

// Fig. 11: estimated vs true elbow x, y, z (world), each on its own millimetre scale, and the
// error; one panel each so that errors of a few millimetres show.
void writeFig11(const std::string& path, std::size_t k, const Pose& pose,
                const std::vector<TrackPoint>& track, const std::string& stamp) {
  std::vector<Panel> panels;
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    Series tr, es;
    tr.colour = es.colour = paletteColour(static_cast<std::size_t>(a));
    es.line = LineStyle::dashed;
    for (const TrackPoint& p : track) {
      tr.x.push_back(p.t_s);
      tr.y.push_back(1e3 * p.W_true[a]);
      es.x.push_back(p.t_s);
      es.y.push_back(1e3 * p.W_est[a]);
    }
    panels.push_back({{tr, es}, std::string("elbow ") + axes[a] + " [mm]", {}, {}});
  }
  panels[0].legend_extra = {{"true", {70, 70, 70}, LineStyle::solid},
                            {"estimated", {70, 70, 70}, LineStyle::dashed}};
  Series err;
  err.label = "|estimated - true|";
  err.colour = Colour{60, 60, 60};
  for (const TrackPoint& p : track) {
    err.x.push_back(p.t_s);
    err.y.push_back(p.error_mm);
  }
  panels.push_back({{err}, "error [mm]", {}, {}});
  PanelPlotConfig pc;
  pc.plot.height_px = 1000;
  pc.plot.stamp = stamp;
  pc.plot.title = "Fig. 11 (ours), case " + std::to_string(k) + ": elbow, psi0 " +
                  fixed(pose.psi_deg, 0) + " deg, pitch " + fixed(pose.pitch_deg, 0) + " deg";
  pc.plot.x_label = "t [s]";
  pc.plot.caption =
      "True (solid) and estimated (dashed) elbow position in the world frame, "
      "one panel and scale per axis, while the interactive robot stretches the "
      "arm; the estimator sees only the hand (fitted Q). Bottom: the distance "
      "between the two.";
  writeImageAtomic(path, panelPlot(panels, pc));
}

void writeErrorsFigure(const std::filesystem::path& out, const std::vector<CaseEval>& evals,
                       const std::vector<std::size_t>& ks, const std::string& stamp) {
  std::vector<Series> err_series;
  for (std::size_t i = 0; i < evals.size(); ++i) {
    Series e_fit;
    e_fit.label = "case " + std::to_string(ks[i]);
    for (const TrackPoint& p : evals[i].track) {
      e_fit.x.push_back(p.t_s);
      e_fit.y.push_back(p.error_mm);
    }
    err_series.push_back(e_fit);
  }
  if (err_series.empty())
    return;
  PlotConfig pc;
  pc.title = "Elbow estimation error over the stretch (fitted Q)";
  pc.stamp = stamp;
  pc.x_label = "t [s]";
  pc.y_label = "|p_e - p_e_hat| [mm]";
  pc.caption =
      "Distance between the estimated and the true elbow for each evaluated case, "
      "Q fitted on pose 0; the estimator sees only the hand.";
  writeImageAtomic((out / "fig11_errors.png").string(), linePlot(err_series, pc));
}

// The evaluated cases (k >= 1 with samples), in case order.
struct Evaluation {
  Eigen::Vector4d Q_fit;
  std::vector<std::size_t> ks;  ///< the case index of each eval
  std::vector<CaseEval> evals;
  const CaseEval* of(std::size_t k) const {
    for (std::size_t i = 0; i < ks.size(); ++i)
      if (ks[i] == k)
        return &evals[i];
    return nullptr;
  }
};

Evaluation evaluate(const std::vector<Case>& cases, const Eigen::Vector3d& hint) {
  Evaluation ev;
  ev.Q_fit = fitQFromCase(cases[0], hint);
  std::printf("Q fitted on pose 0 = diag(%.2f, %.2f, %.2f, %.2f)\n", ev.Q_fit[0], ev.Q_fit[1],
              ev.Q_fit[2], ev.Q_fit[3]);
  for (std::size_t k = 1; k < cases.size(); ++k) {
    if (cases[k].rec.empty())
      continue;
    ev.ks.push_back(k);
    ev.evals.push_back(evaluateCase(cases[k], hint, ev.Q_fit));
  }
  return ev;
}

void writeTableII(const std::filesystem::path& out, const std::vector<Case>& cases,
                  const Evaluation& ev) {
  std::vector<std::vector<double>> table;
  for (std::size_t i = 0; i < ev.ks.size(); ++i) {
    const Case& c = cases[ev.ks[i]];
    const CaseEval& e = ev.evals[i];
    table.push_back({static_cast<double>(ev.ks[i]), c.pose.psi_deg, c.pose.pitch_deg, c.psi_end_deg,
                     e.fit.max_m * 1e3, e.fit.avg_m * 1e3, e.paper.max_m * 1e3, e.paper.avg_m * 1e3,
                     e.ident.max_m * 1e3, e.ident.avg_m * 1e3});
  }
  writeCsvAtomic((out / "table_II.csv").string(),
                 {"case", "psi_start_deg", "pitch_deg", "psi_end_deg", "error_max_mm",
                  "error_avg_mm", "paper_Q_error_max_mm", "paper_Q_error_avg_mm",
                  "identity_Q_error_max_mm", "identity_Q_error_avg_mm"},
                 table);
}

nlohmann::json casesJson(const std::vector<Case>& cases, const Evaluation& ev) {
  nlohmann::json out;
  for (std::size_t k = 1; k < cases.size(); ++k) {
    const Case& c = cases[k];
    nlohmann::json cj = {{"case", k},
                         {"psi_start_deg", c.pose.psi_deg},
                         {"pitch_deg", c.pose.pitch_deg},
                         {"status", c.status}};
    if (const CaseEval* e = ev.of(k))
      cj.update({{"psi_end_deg", c.psi_end_deg},
                 {"error_max_mm", e->fit.max_m * 1e3},
                 {"error_avg_mm", e->fit.avg_m * 1e3},
                 {"paper_Q_error_max_mm", e->paper.max_m * 1e3},
                 {"paper_Q_error_avg_mm", e->paper.avg_m * 1e3},
                 {"identity_Q_error_max_mm", e->ident.max_m * 1e3},
                 {"identity_Q_error_avg_mm", e->ident.avg_m * 1e3},
                 {"online_vs_replay_max_mm", e->online_vs_replay_m * 1e3}});
    out.push_back(cj);
  }
  return out;
}

nlohmann::json resultsJson(const PostureConfig& c, double duration_s,
                           const std::vector<Pose>& poses, const std::vector<Case>& cases,
                           const Evaluation& ev) {
  const Eigen::Vector4d& Q_fit = ev.Q_fit;
  const Eigen::Vector4d Q_paper = EstimatorConfig{}.Q_diag;
  nlohmann::json results;
  results["experiment"] = "posture";
  results["quick"] = c.o.quick;
  results["duration_s"] = duration_s;
  results["Q_fitted"] = {Q_fit[0], Q_fit[1], Q_fit[2], Q_fit[3]};
  results["Q_paper"] = {Q_paper[0], Q_paper[1], Q_paper[2], Q_paper[3]};
  results["fit_pose"] = {{"psi_deg", poses[0].psi_deg}, {"pitch_deg", poses[0].pitch_deg}};
  results["cases"] = casesJson(cases, ev);
  results["paper_table_II"] = {
      {"error_max_mm", kPaperMaxMm},
      {"error_avg_mm", kPaperAvgMm},
      {"rnn_position_only", {{"max_mm", kRnnPosMaxMm}, {"avg_mm", kRnnPosAvgMm}}},
      {"rnn_with_features", {{"max_mm", kRnnFeatMaxMm}, {"avg_mm", kRnnFeatAvgMm}}}};
  return results;
}

std::vector<std::vector<std::string>> oursRows(const std::vector<Case>& cases,
                                               const Evaluation& ev) {
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 1; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const CaseEval* e = ev.of(k);
    if (!e) {
      rows.push_back({std::to_string(k), fixed(c.pose.psi_deg, 0), fixed(c.pose.pitch_deg, 0), "-",
                      "-", "-", "-", "-", "-", "-", c.status});
      continue;
    }
    rows.push_back({std::to_string(k), fixed(c.pose.psi_deg, 0), fixed(c.pose.pitch_deg, 0),
                    fixed(c.psi_end_deg, 1), fixed(e->fit.max_m * 1e3, 1),
                    fixed(e->fit.avg_m * 1e3, 1), fixed(e->paper.max_m * 1e3, 1),
                    fixed(e->paper.avg_m * 1e3, 1), fixed(e->ident.max_m * 1e3, 1),
                    fixed(e->ident.avg_m * 1e3, 1), c.status});
  }
  return rows;
}

std::string reportMarkdown(const ExperimentOptions& o, double duration_s,
                           const std::vector<Pose>& poses, const std::vector<Case>& cases,
                           const Evaluation& ev, double wall_s) {
  const Eigen::Vector4d& Q_fit = ev.Q_fit;
  std::string md = "# Posture estimation (Table II, Fig. 11)\n\n";
  if (o.quick)
    md += "**" + quickNotice(o) + "**\n\n";
  md +=
      "Stretches by the optimal stretch controller in the twin (compliant mannequin arm, no "
      "sleeve, dressing robot still), " +
      fixed(duration_s, 1) + " s each. Q fitted (17)-(19) on the true angles of pose 0 (psi0 " +
      fixed(poses[0].psi_deg, 0) + " deg, pitch " + fixed(poses[0].pitch_deg, 0) +
      " deg) at 100 Hz: Q = diag(" + fixed(Q_fit[0], 2) + ", " + fixed(Q_fit[1], 2) + ", " +
      fixed(Q_fit[2], 2) + ", " + fixed(Q_fit[3], 2) +
      "); paper (19): diag(207.89, 654.28, 99.89, 184.65). Errors of the estimated elbow over "
      "the whole stretch; the estimator is replayed on the measured hand positions recorded "
      "in the loop (the stretch follows the measured hand, so Q hardly changes the motion).\n\n";
  md += "## Paper\n\n";
  md += markdownTable(
      {"", "case 1", "case 2", "case 3", "case 4", "RNN position only", "RNN with features"},
      {{"error_max (mm), paper", "28", "26", "32", "28", "44", "25"},
       {"error_avg (mm), paper", "17", "14", "23", "15", "41", "24"}});
  md += "\n## Ours\n\n";
  md += markdownTable(
      {"case", "psi0 (deg)", "pitch (deg)", "psi end (deg)", "error_max (mm), fitted Q",
       "error_avg (mm), fitted Q", "error_max (mm), paper Q", "error_avg (mm), paper Q",
       "error_max (mm), identity Q", "error_avg (mm), identity Q", "status"},
      oursRows(cases, ev));
  md += "\n![Fig. 11 errors](fig11_errors.png)\n\n";
  for (const std::size_t k : ev.ks)
    md += "![Fig. 11 case " + std::to_string(k) + "](fig11_case" + std::to_string(k) + ".png)\n";
  md +=
      "\nDifferences from the paper: ground truth is the twin's arm, not XSens; the person is "
      "the twin's compliant joint-stiffness arm, not a human; the RNN figures are the paper's "
      "(not rerun).\n\nWall time: " +
      fixed(wall_s, 1) + " s.\n";
  return md;
}

std::vector<Case> runStretches(const PostureConfig& c, const Scenario& base,
                               const std::vector<Pose>& poses, double duration_s) {
  ProcessPoolConfig pc;
  pc.workers = c.o.jobs;
  std::printf("armscye-posture: %zu stretches of %.1f s\n", poses.size(), duration_s);
  const auto raw = runInChildren(
      static_cast<int>(poses.size()),
      [&](int i) { return stretchJob(base, poses[static_cast<std::size_t>(i)], duration_s); }, pc);
  std::vector<Case> cases;
  for (std::size_t i = 0; i < poses.size(); ++i)
    cases.push_back(parseCase(poses[i], raw[i]));
  if (cases[0].rec.empty())
    throw std::runtime_error("the Q-fitting stretch (pose 0) failed: " + cases[0].status);
  return cases;
}

int run(const PostureConfig& c) {
  validateExperimentOptions(c.o);
  if (c.o.quick)
    std::printf("armscye-posture: %s\n", quickNotice(c.o).c_str());
  if (c.duration_s < 0.0 || c.duration_s > 60.0)
    throw InputError("--duration: expected 0 to 60 s");
  const double duration_s = c.duration_s == 0.0 ? (c.o.quick ? 2.0 : 4.0) : c.duration_s;
  const double t0 = wallClockSeconds();
  const std::filesystem::path out(c.o.out);
  // the policy is irrelevant here: load the base as a knot path so no policy file is needed
  const Scenario base = loadScenario(c.scenario_path, {"knot-path", std::nullopt});
  const std::vector<Pose> poses = makePoses(c);
  clearOwnOutputs(out.string(), {"results.json", "report.md", "table_II.csv", "case*.csv",
                                 "stretch*.csv", "fig11_case*.png", "fig11_errors.png"});
  std::filesystem::create_directories(out);
  const std::vector<Case> cases = runStretches(c, base, poses, duration_s);

  const Evaluation ev = evaluate(cases, base.controller.D_towards_body);
  for (std::size_t i = 0; i < ev.ks.size(); ++i) {
    const std::string name = "case" + std::to_string(ev.ks[i]);
    writeTrackCsv((out / (name + ".csv")).string(), ev.evals[i].track);
    writeFig11((out / ("fig11_" + name + ".png")).string(), ev.ks[i], cases[ev.ks[i]].pose,
               ev.evals[i].track, quickStamp(c.o));
  }
  for (std::size_t k = 0; k < cases.size(); ++k)
    if (!cases[k].rec.empty())
      writeStretchCsv((out / ("stretch" + std::to_string(k) + ".csv")).string(), cases[k]);
  writeTableII(out, cases, ev);
  writeErrorsFigure(out, ev.evals, ev.ks, quickStamp(c.o));
  nlohmann::json results = resultsJson(c, duration_s, poses, cases, ev);
  const double wall = wallClockSeconds() - t0;
  results["wall_time_s"] = wall;
  writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");
  writeFileAtomic((out / "report.md").string(),
                  reportMarkdown(c.o, duration_s, poses, cases, ev, wall));
  std::printf("armscye-posture: wall %.1f s, wrote %s\n", wall,
              (out / "report.md").string().c_str());
  return 0;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Table II / Fig. 11: posture estimation on the twin's stretches", "armscye-posture");
  PostureConfig c;
  addOptions(app, c);
  return runCli(app, argc, argv, [&]() -> int { return run(c); });
}
