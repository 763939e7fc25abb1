#include "engine/episode/episode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "engine/episode/scheme_setup.hpp"
#include "engine/io/number_text.hpp"

namespace armscye {
namespace {

double wallSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// Samples of a full-length episode (+ the first and the last), to reserve the geometry's arrays.
std::size_t expectedSamples(const Scenario& sc, const GeometryConfig& geometry) {
  const double interval = std::max({sc.outcome.sample_interval_s, geometry.interval_s, 1e-6});
  const double n = sc.limits.duration_s / interval + 2.0;
  return std::isfinite(n) && n > 0.0 ? static_cast<std::size_t>(std::min(n, 1e9)) : 0;
}

}  // namespace

std::string outcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::running:
      return "running";
    case Outcome::success:
      return "success";
    case Outcome::stuck_at_elbow:
      return "stuck_at_elbow";
    case Outcome::slip:
      return "slip";
    case Outcome::collision:
      return "collision";
    case Outcome::stopped_short:
      return "stopped_short";
    case Outcome::timeout:
      return "timeout";
    case Outcome::physics_failure:
      return "physics_failure";
  }
  return "?";
}

Episode::Episode(const Scenario& scenario, std::unique_ptr<DressingPolicy> policy,
                 const GeometryConfig& geometry)
    : scenario_(scenario),
      recorder_(scenario),
      geometry_(geometry, expectedSamples(scenario, geometry)) {
  if (!policy)
    throw std::invalid_argument("Episode: no policy");
  wall_start_ = wallSeconds();
  scene_ = std::make_unique<DressingScene>(scenario_.scene);
  scheme_ = makeDressingScheme(scenario_, *scene_, std::move(policy));
  const DressingScene* scene = scene_.get();
  guard_ =
      std::make_unique<LookaheadGuard>(scenario_, [scene] { return scene->robotD().tcpPoseW(); });
  scheme_->setMonitor(guard_.get());
  rng_.seed(scenario_.scene.seed * 0x9E3779B97F4A7C15ULL + 17);
  if (scene_->cloth())
    grasped0_ = static_cast<int>(scene_->cloth()->graspedNodes().size());
  arc0_ = elbowArcProgress(worldDressingFrame(scene_->model().W_posture0));
  last_cmd_.estimate = scene_->initialPostureD();
  last_cmd_.psi_estimate = elbowAngle(last_cmd_.estimate);
  last_cmd_.target.x_target = toCartesianTarget(scene_->stateD()).position;
  record();
}

Episode::~Episode() = default;

ArmPosture Episode::estimateWorld() const {
  return transformPosture(scenario_.scene.W_T_B_D, last_cmd_.estimate);
}

void Episode::event(const std::string& type, const std::string& detail, double value,
                    const std::string& unit) {
  result_.events.push_back({scene_->time(), type, detail, value, unit});
}

bool Episode::step() {
  if (done())
    return false;
  return control() && actuate() && judgeTick();
}

bool Episode::control() {
  // sense (with measurement noise on the hand, if configured) -> the scheme
  RobotState state_I = scene_->stateI();
  if (scenario_.hand_position_noise > 0.0) {
    std::normal_distribution<double> n(0.0, scenario_.hand_position_noise);
    for (int i = 12; i < 15; ++i)
      state_I.O_T_EE[static_cast<std::size_t>(i)] += n(rng_);
  }
  ArmPosture measured;
  const bool ground_truth = scenario_.posture_source == PostureSource::ground_truth;
  if (ground_truth)
    measured = scene_->groundTruthIn(scenario_.scene.W_T_B_D);
  last_cmd_ = scheme_->update(state_I, scene_->stateD(), scene_->time(), scenario_.scene.dt,
                              ground_truth ? &measured : nullptr);

  // what the scheme did: start, halt, convergence
  if (last_cmd_.started_now) {
    judgeStart(judge_, scene_->time());
    t_dressing_start_ = scene_->time();
    event("dressing_start", "policy " + scheme_->policy().name() + " starts");
    result_.W_planned = guard_->planned();
  }
  if (last_cmd_.halt == SchemeHalt::vetoed) {
    if (!guard_->vetoEvent().type.empty())
      result_.events.push_back(guard_->vetoEvent());
    finish(guard_->vetoOutcome(), guard_->vetoDetail());
    return false;
  }
  if (last_cmd_.halt == SchemeHalt::non_finite_target) {
    finish(Outcome::physics_failure, "policy: non-finite target");
    return false;
  }
  if (last_cmd_.gate_opened_now != GateOpened::not_yet) {
    const GateOpened why = last_cmd_.gate_opened_now;
    event("gate_opened",
          std::string("D passes the elbow gate: ") +
              (why == GateOpened::psi_reached       ? "the estimated elbow angle reached psi*"
               : why == GateOpened::stretch_settled ? "the stretch settled"
                                                    : "the wait timed out"),
          last_cmd_.gate_wait_s, "s");
    result_.metrics.gate_wait_s = last_cmd_.gate_wait_s;
  }
  if (last_cmd_.converged_now) {
    converged_ = true;
    t_converged_ = scene_->time();
    result_.metrics.time_to_converge_s = t_converged_ - t_dressing_start_;
    recorder_.markConverged(t_converged_);
    event("policy_converged", "the policy reached its goal, s = " + fixedText(last_cmd_.target.s),
          last_cmd_.target.s, "1");
  }
  return true;
}

bool Episode::actuate() {
  const SceneTickReport r = scene_->step({last_cmd_.tau_I, last_cmd_.tau_D});
  result_.metrics.cloth_steps += r.cloth_steps;
  if (scene_->failed()) {
    finish(Outcome::physics_failure, scene_->failureReason());
    return false;
  }
  return true;
}

bool Episode::judgeTick() {
  // observe: grasp releases, and a sample when one is due
  JudgeObservation ob;
  ob.t = scene_->time();
  ob.grasped_initial = grasped0_;
  ob.grasped_now = grasped0_;
  if (const ClothWorld* cloth = scene_->cloth()) {
    const auto& slips = cloth->slipEvents();
    if (slips.size() > slips_seen_) {
      if (slips_seen_ == 0)
        event("slip_start",
              "first node slipped: pull " + fixedText(slips.front().pull, 2) + " N > limit " +
                  fixedText(slips.front().limit, 2) + " N",
              slips.front().pull, "N");
      slips_seen_ = slips.size();
    }
    ob.grasped_now = static_cast<int>(cloth->graspedNodes().size());
    ob.last_slip_pull_N = slips.empty() ? 0.0 : slips.back().pull;
  }
  if (recorder_.due(ob.t)) {
    record();
    ob.sample = &result_.samples.back();
    ob.arc = elbowArcProgress(recorder_.frame());
  }
  ob.latest = &result_.samples.back();
  ob.dressing = last_cmd_.dressing;
  ob.converged = converged_;
  ob.t_converged = t_converged_;

  // judge
  Verdict v = judge(scenario_.outcome, scenario_.limits, judge_, ob);
  for (EpisodeEvent& e : v.events) {
    if (e.type == "elbow_passage")
      result_.metrics.psi_at_elbow_passage_deg = e.value;  // the event's value is in degrees
    result_.events.push_back(std::move(e));
  }
  if (v.outcome != Outcome::running) {
    result_.metrics.not_at_rest = v.not_at_rest;
    if (v.at_rest)
      result_.metrics.time_to_rest_s = v.t_rest_s - t_converged_;
    finish(v.outcome, v.detail);
    return false;
  }
  return true;
}

void Episode::record(bool last) {
  ControlSnapshot c;
  c.s_policy = last_cmd_.dressing ? last_cmd_.target.s : 0.0;
  c.psi_estimate = last_cmd_.psi_estimate;
  c.W_estimate = estimateWorld();
  c.W_p_target = scenario_.scene.W_T_B_D * last_cmd_.target.x_target;
  c.W_f_arm = scene_->clothOnArmFiltered();
  recorder_.record(*scene_, c, result_);
  geometry_.record(*scene_, c.W_estimate, last);
}

void Episode::finish(Outcome outcome, const std::string& detail) {
  if (done())
    return;
  record(true);
  result_.outcome = outcome;
  result_.detail = detail;
  recorder_.finish(*scene_, result_);
  result_.metrics.wall_time_s = wallSeconds() - wall_start_;
  event("end", outcomeName(outcome) + ": " + detail);
}

const EpisodeResult& Episode::run() {
  while (step()) {
  }
  return result_;
}

}  // namespace armscye
