// armscye-posture: Table II and Fig. 11 of the paper in the twin. From each starting pose
// (elbow angle, upper-arm pitch) the interactive robot stretches the compliant arm with the
// optimal stretch controller while the dressing robot holds still (no sleeve: the stretch is the
// experiment). The measured hand (robot I's TCP through the calibration, exactly what the
// estimator sees) and the true posture are recorded at 1 kHz. Q is fitted (17)-(19) on the true
// joint angles of the first pose's stretch; the estimator is then replayed on the other poses'
// measured hands with the fitted Q, the paper's Q (19) and identity, and its elbow error is
// compared with the paper's four cases and the RNN baselines.
// Outputs in --out: results.json, table_II.csv, case<k>.csv, fig11_case<k>.png,
// fig11_errors.png, report.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "controllers/bimanual_controller.hpp"
#include "controllers/posture_estimator.hpp"
#include "engine/batch/process_pool.hpp"
#include "engine/episode/experiment_support.hpp"
#include "engine/episode/scheme_setup.hpp"
#include "engine/io/cli_support.hpp"
#include "engine/io/csv_table.hpp"
#include "engine/report/figures.hpp"
#include "engine/sim/dressing_scene.hpp"

namespace {

using namespace armscye;
constexpr double kDeg = M_PI / 180.0;

// The paper's Table II (controllers/README.md §8).
const std::vector<double> kPaperMaxMm = {28, 26, 32, 28};
const std::vector<double> kPaperAvgMm = {17, 14, 23, 15};
constexpr double kRnnPosMaxMm = 44, kRnnPosAvgMm = 41, kRnnFeatMaxMm = 25, kRnnFeatAvgMm = 24;

struct Pose {
  double psi_deg;
  double pitch_deg;
};

std::vector<double> vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d vec3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// One stretch in the twin (runs in a child). Returns JSON with the 1 kHz record.
std::string stretchJob(const Scenario& base, const Pose& pose, double duration_s) {
  DressingSceneConfig c = base.scene;
  c.with_cloth = false;
  c.elbow_angle = pose.psi_deg * kDeg;
  c.upper_arm_pitch = pose.pitch_deg * kDeg;
  c.behaviour.mode = HumanMode::compliant;
  nlohmann::json j;
  try {
    DressingScene scene(c);
    BimanualConfig bc = makeDressingSchemeConfig(base, scene.model()).bimanual;
    bc.stretch_enabled = true;
    BimanualController ctrl(bc, scene.initialPostureD(), scene.stateI());
    ctrl.setDressingTarget(toCartesianTarget(scene.stateD()));  // D holds still
    const Eigen::Isometry3d& W_T_B = c.W_T_B_D;
    j["initial_D"] = {vec(scene.initialPostureD().p_s), vec(scene.initialPostureD().p_e),
                      vec(scene.initialPostureD().p_h)};
    j["W_T_B_D"] = std::vector<double>(W_T_B.matrix().data(), W_T_B.matrix().data() + 16);
    std::vector<std::vector<double>> rec;
    const long long n = std::llround(duration_s / c.dt);
    for (long long i = 0; i < n && !scene.failed(); ++i) {
      const ArmPosture truth = scene.groundTruthIn(W_T_B);
      const Eigen::Vector3d hand = handInDressingFrame(bc.calibration, scene.stateI().O_T_EE);
      const Eigen::Vector3d est = ctrl.estimator().posture.p_e;
      rec.push_back({scene.time(), hand.x(), hand.y(), hand.z(), truth.p_s.x(), truth.p_s.y(),
                     truth.p_s.z(), truth.p_e.x(), truth.p_e.y(), truth.p_e.z(), truth.p_h.x(),
                     truth.p_h.y(), truth.p_h.z(), est.x(), est.y(), est.z()});
      scene.tick([&](const RobotState& state_I, const RobotState& state_D, double h) {
        const BimanualCommand cmd = ctrl.update(state_I, state_D, h);
        return SceneCommand{cmd.tau_I, cmd.tau_D};
      });
    }
    j["failed"] = scene.failed();
    j["failure"] = scene.failureReason();
    j["record"] = rec;
  } catch (const std::exception& e) {
    j["setup_failure"] = e.what();
  }
  return j.dump();
}

struct Replay {
  double max_m = 0.0, avg_m = 0.0;
  std::vector<Eigen::Vector3d> p_e;  // estimate, D frame
};

// The estimator replayed on the measured hands with weights Q.
using Record = std::vector<std::vector<double>>;

Replay replay(const ArmModel& model, const ArmPosture& initial, const Record& rec,
              const Eigen::Vector4d& Q) {
  EstimatorConfig ec;
  ec.Q_diag = Q;
  EstimatorState st = initEstimator(model, initial);
  Replay r;
  for (std::size_t i = 0; i < rec.size(); ++i) {
    const auto& row = rec[i];
    // the controller estimates in the tick after sensing row i, so row i's estimate is the
    // state before the i-th update (the same alignment as the online record)
    const Eigen::Vector3d truth(row[7], row[8], row[9]);
    const double e = (st.posture.p_e - truth).norm();
    r.max_m = std::max(r.max_m, e);
    r.avg_m += e / static_cast<double>(rec.size());
    r.p_e.push_back(st.posture.p_e);
    estimateStep(model, ec, st, Eigen::Vector3d(row[1], row[2], row[3]));
  }
  return r;
}

}  // namespace

// CLI11 set-up throws only on programming errors (an option added twice); runCli() maps
// every failure of a run to an exit status.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app("Table II / Fig. 11: posture estimation on the twin's stretches", "armscye-posture");
  ExperimentOptions o;
  o.out = "out/posture";
  std::string scenario_path = sourceTreePath("assets/scenarios/default.yaml");
  double duration_s = 0.0;
  addExperimentOptions(app, o);
  app.add_option("--scenario", scenario_path, "base scenario (arm, robots, stretch gains)")
      ->capture_default_str();
  app.add_option("--duration", duration_s, "stretch duration [s]; 0 = 4 (quick: 2)");
  return runCli(app, argc, argv, [&]() -> int {
    validateExperimentOptions(o);
    if (duration_s < 0.0 || duration_s > 60.0)
      throw InputError("--duration: expected 0 to 60 s");
    if (duration_s == 0.0)
      duration_s = o.quick ? 2.0 : 4.0;
    const double t0 = wallClockSeconds();
    const std::filesystem::path out(o.out);
    std::filesystem::create_directories(out);
    // the policy is irrelevant here: load the base as a knot path so no policy file is needed
    const Scenario base = loadScenarioWith(scenario_path, {"knot-path", std::nullopt});
    // case 0 fits Q; the others are evaluated (--trials adds poses beyond the first six)
    std::vector<Pose> poses = {{100, 0}, {80, 0}, {90, 10}, {110, -10}, {120, 5}, {70, 0}};
    const int extra = o.trials > 6 ? o.trials - 6 : 0;
    for (int k = 0; k < extra; ++k)
      poses.push_back({75.0 + 7.0 * (k % 8), -10.0 + 5.0 * (k % 5)});

    ProcessPoolConfig pc;
    pc.workers = o.jobs;
    std::printf("armscye-posture: %zu stretches of %.1f s\n", poses.size(), duration_s);
    const auto raw = runInChildren(
        static_cast<int>(poses.size()),
        [&](int i) { return stretchJob(base, poses[static_cast<std::size_t>(i)], duration_s); },
        pc);

    struct Case {
      Pose pose;
      std::string status = "ok";
      Record rec;
      ArmPosture initial;
      Eigen::Isometry3d W_T_B = Eigen::Isometry3d::Identity();
      double psi_end_deg = 0.0;
    };
    std::vector<Case> cases;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      Case c;
      c.pose = poses[i];
      nlohmann::json j;
      if (raw[i])
        j = nlohmann::json::parse(*raw[i], nullptr, false);
      if (!raw[i] || j.is_discarded()) {
        c.status = "crashed";
      } else if (j.contains("setup_failure")) {
        c.status = "setup_failure: " + j["setup_failure"].get<std::string>();
      } else if (j["record"].size() < 2) {
        c.status = "no samples";
      } else {
        if (j["failed"].get<bool>())
          c.status = "scene failed: " + j["failure"].get<std::string>();
        c.rec = j["record"].get<Record>();
        c.initial = {vec3(j["initial_D"][0]), vec3(j["initial_D"][1]), vec3(j["initial_D"][2])};
        std::vector<double> m = j["W_T_B_D"];
        c.W_T_B.matrix() = Eigen::Map<const Eigen::Matrix4d>(m.data());
        const auto& last = c.rec.back();
        ArmPosture end;
        end.p_s = Eigen::Vector3d(last[4], last[5], last[6]);
        end.p_e = Eigen::Vector3d(last[7], last[8], last[9]);
        end.p_h = Eigen::Vector3d(last[10], last[11], last[12]);
        c.psi_end_deg = elbowAngle(end) / kDeg;
      }
      cases.push_back(std::move(c));
    }
    if (cases[0].rec.empty())
      throw std::runtime_error("the Q-fitting stretch (pose 0) failed: " + cases[0].status);

    // Q from the first stretch's true angles, at 100 Hz (a motion-capture rate)
    const Eigen::Vector3d hint = base.controller.D_towards_body;
    const ArmModel fit_model = makeArmModel(cases[0].initial, hint);
    std::vector<ArmPosture> fit_postures;
    for (std::size_t i = 0; i < cases[0].rec.size(); i += 10) {
      const auto& r = cases[0].rec[i];
      ArmPosture p;
      p.p_s = Eigen::Vector3d(r[4], r[5], r[6]);
      p.p_e = Eigen::Vector3d(r[7], r[8], r[9]);
      p.p_h = Eigen::Vector3d(r[10], r[11], r[12]);
      fit_postures.push_back(p);
    }
    const Eigen::Vector4d Q_fit = fitQ(anglesOf(fit_model, fit_postures));
    const Eigen::Vector4d Q_paper = EstimatorConfig{}.Q_diag;
    std::printf("Q fitted on pose 0 = diag(%.2f, %.2f, %.2f, %.2f)\n", Q_fit[0], Q_fit[1], Q_fit[2],
                Q_fit[3]);

    nlohmann::json results;
    results["experiment"] = "posture";
    results["quick"] = o.quick;
    results["duration_s"] = duration_s;
    results["Q_fitted"] = {Q_fit[0], Q_fit[1], Q_fit[2], Q_fit[3]};
    results["Q_paper"] = {Q_paper[0], Q_paper[1], Q_paper[2], Q_paper[3]};
    results["fit_pose"] = {{"psi_deg", poses[0].psi_deg}, {"pitch_deg", poses[0].pitch_deg}};
    std::vector<std::vector<double>> table;
    std::vector<std::vector<std::string>> md_rows;
    std::vector<Series> err_series;
    for (std::size_t k = 1; k < cases.size(); ++k) {
      const Case& c = cases[k];
      nlohmann::json cj = {{"case", k},
                           {"psi_start_deg", c.pose.psi_deg},
                           {"pitch_deg", c.pose.pitch_deg},
                           {"status", c.status}};
      if (c.rec.empty()) {
        results["cases"].push_back(cj);
        md_rows.push_back({std::to_string(k), fixed(c.pose.psi_deg, 0), fixed(c.pose.pitch_deg, 0),
                           "-", "-", "-", "-", "-", "-", "-", c.status});
        continue;
      }
      const ArmModel model = makeArmModel(c.initial, hint);
      const Replay fit = replay(model, c.initial, c.rec, Q_fit);
      const Replay paper = replay(model, c.initial, c.rec, Q_paper);
      const Replay ident = replay(model, c.initial, c.rec, Eigen::Vector4d::Ones());
      // the online (in-loop, paper Q) estimate must match the paper-Q replay: an oracle
      double online_vs_replay = 0.0;
      std::vector<std::vector<double>> rows;
      Series e_fit;
      e_fit.label = "case " + std::to_string(k);
      for (std::size_t i = 0; i < c.rec.size(); ++i) {
        const auto& r = c.rec[i];
        const Eigen::Vector3d online(r[13], r[14], r[15]);
        online_vs_replay = std::max(online_vs_replay, (online - paper.p_e[i]).norm());
        const Eigen::Vector3d W_true = c.W_T_B * Eigen::Vector3d(r[7], r[8], r[9]);
        const Eigen::Vector3d W_est = c.W_T_B * fit.p_e[i];
        const double e = (W_true - W_est).norm();
        if (i % 10 == 0) {
          rows.push_back(
              {r[0], W_true.x(), W_true.y(), W_true.z(), W_est.x(), W_est.y(), W_est.z(), e * 1e3});
          e_fit.x.push_back(r[0]);
          e_fit.y.push_back(e * 1e3);
        }
      }
      err_series.push_back(e_fit);
      const std::string name = "case" + std::to_string(k);
      writeCsvAtomic((out / (name + ".csv")).string(),
                     {"t", "true_elbow_x", "true_elbow_y", "true_elbow_z", "est_elbow_x",
                      "est_elbow_y", "est_elbow_z", "error_mm"},
                     rows);
      // Fig. 11: estimated vs true elbow x, y, z (world)
      std::vector<Series> s;
      const char* axes[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        Series tr, es;
        tr.label = std::string("true ") + axes[a];
        es.label = std::string("estimated ") + axes[a];
        tr.colour = es.colour = paletteColour(static_cast<std::size_t>(a));
        es.line = LineStyle::dashed;
        for (const auto& row : rows) {
          tr.x.push_back(row[0]);
          tr.y.push_back(row[1 + a]);
          es.x.push_back(row[0]);
          es.y.push_back(row[4 + a]);
        }
        s.push_back(tr);
        s.push_back(es);
      }
      PlotConfig pc2;
      pc2.title = "Fig. 11 (ours), case " + std::to_string(k) + ": elbow, psi0 " +
                  fixed(c.pose.psi_deg, 0) + " deg, pitch " + fixed(c.pose.pitch_deg, 0) + " deg";
      pc2.x_label = "t [s]";
      pc2.y_label = "elbow position, world [m]";
      writeImageAtomic((out / ("fig11_" + name + ".png")).string(), linePlot(s, pc2));

      table.push_back({static_cast<double>(k), c.pose.psi_deg, c.pose.pitch_deg, c.psi_end_deg,
                       fit.max_m * 1e3, fit.avg_m * 1e3, paper.max_m * 1e3, paper.avg_m * 1e3,
                       ident.max_m * 1e3, ident.avg_m * 1e3});
      cj.update({{"psi_end_deg", c.psi_end_deg},
                 {"error_max_mm", fit.max_m * 1e3},
                 {"error_avg_mm", fit.avg_m * 1e3},
                 {"paper_Q_error_max_mm", paper.max_m * 1e3},
                 {"paper_Q_error_avg_mm", paper.avg_m * 1e3},
                 {"identity_Q_error_max_mm", ident.max_m * 1e3},
                 {"identity_Q_error_avg_mm", ident.avg_m * 1e3},
                 {"online_vs_replay_max_mm", online_vs_replay * 1e3}});
      results["cases"].push_back(cj);
      md_rows.push_back({std::to_string(k), fixed(c.pose.psi_deg, 0), fixed(c.pose.pitch_deg, 0),
                         fixed(c.psi_end_deg, 1), fixed(fit.max_m * 1e3, 1),
                         fixed(fit.avg_m * 1e3, 1), fixed(paper.max_m * 1e3, 1),
                         fixed(paper.avg_m * 1e3, 1), fixed(ident.max_m * 1e3, 1),
                         fixed(ident.avg_m * 1e3, 1), c.status});
    }
    writeCsvAtomic((out / "table_II.csv").string(),
                   {"case", "psi_start_deg", "pitch_deg", "psi_end_deg", "error_max_mm",
                    "error_avg_mm", "paper_Q_error_max_mm", "paper_Q_error_avg_mm",
                    "identity_Q_error_max_mm", "identity_Q_error_avg_mm"},
                   table);
    if (!err_series.empty()) {
      PlotConfig pc3;
      pc3.title = "Elbow estimation error over the stretch (fitted Q)";
      pc3.x_label = "t [s]";
      pc3.y_label = "|p_e - p_e_hat| [mm]";
      writeImageAtomic((out / "fig11_errors.png").string(), linePlot(err_series, pc3));
    }
    results["paper_table_II"] = {
        {"error_max_mm", kPaperMaxMm},
        {"error_avg_mm", kPaperAvgMm},
        {"rnn_position_only", {{"max_mm", kRnnPosMaxMm}, {"avg_mm", kRnnPosAvgMm}}},
        {"rnn_with_features", {{"max_mm", kRnnFeatMaxMm}, {"avg_mm", kRnnFeatAvgMm}}}};
    const double wall = wallClockSeconds() - t0;
    results["wall_time_s"] = wall;
    writeFileAtomic((out / "results.json").string(), results.dump(2) + "\n");

    std::string md = "# Posture estimation (Table II, Fig. 11)\n\n";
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
        md_rows);
    md += "\n![Fig. 11 errors](fig11_errors.png)\n\n";
    for (std::size_t k = 1; k < cases.size(); ++k) {
      if (!cases[k].rec.empty())
        md +=
            "![Fig. 11 case " + std::to_string(k) + "](fig11_case" + std::to_string(k) + ".png)\n";
    }
    md +=
        "\nDifferences from the paper: ground truth is the twin's arm, not XSens; the person is "
        "the twin's compliant joint-stiffness arm, not a human; the RNN figures are the paper's "
        "(not rerun).\n\nWall time: " +
        fixed(wall, 1) + " s.\n";
    writeFileAtomic((out / "report.md").string(), md);
    std::printf("armscye-posture: wall %.1f s, wrote %s\n", wall,
                (out / "report.md").string().c_str());
    return 0;
  });
}
