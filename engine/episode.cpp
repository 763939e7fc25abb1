#include "engine/episode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include "controllers/cartesian_impedance.hpp"
#include "controllers/dressing_coordinate.hpp"

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kRolloutDt = 0.01;  // look-ahead and plan rollouts [s]

double wallSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << v;
  return os.str();
}

Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

// The progress curve's v points up in the world: the shipped policies use v_hint = +z of D's
// base, and robot bases are only yawed.
const Eigen::Vector3d kUpW = Eigen::Vector3d::UnitZ();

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

double windingNumber(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis) {
  if (loop.size() < 3)
    return 0.0;
  const Eigen::Vector3d a = axis.normalized();
  Eigen::Vector3d b1 = a.unitOrthogonal();
  const Eigen::Vector3d b2 = a.cross(b1);
  double sum = 0.0;
  double prev = 0.0;
  bool have_prev = false;
  double first = 0.0;
  for (const Eigen::Vector3d& x : loop) {
    const Eigen::Vector3d u = x - origin;
    const double ang = std::atan2(u.dot(b2), u.dot(b1));
    if (!have_prev) {
      first = ang;
      have_prev = true;
    } else {
      sum += std::remainder(ang - prev, 2.0 * kPi);
    }
    prev = ang;
  }
  sum += std::remainder(first - prev, 2.0 * kPi);
  return sum / (2.0 * kPi);
}

RingProgress ringProgress(const DressingFrame& frame, const std::vector<Eigen::Vector3d>& nodes,
                          const std::vector<int>& ring) {
  RingProgress out;
  if (ring.empty())
    return out;
  std::vector<Eigen::Vector3d> loop;
  loop.reserve(ring.size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  out.s_min = 1e9;
  out.s_max = -1e9;
  for (int v : ring) {
    const Eigen::Vector3d& x = nodes[static_cast<std::size_t>(v)];
    loop.push_back(x);
    c += x;
    const double s = toDressingCoordinate(frame, x).s;
    out.s_min = std::min(out.s_min, s);
    out.s_max = std::max(out.s_max, s);
  }
  c /= static_cast<double>(ring.size());
  out.s_centroid = toDressingCoordinate(frame, c).s;
  const ArmPosture& P = frame.posture;
  out.winding = windingNumber(loop, P.p_e, P.p_s - P.p_e);
  return out;
}

Episode::Episode(const Scenario& scenario, std::unique_ptr<DressingPolicy> policy)
    : scenario_(scenario), policy_(std::move(policy)) {
  if (!policy_)
    throw std::invalid_argument("Episode: no policy");
  wall_start_ = wallSeconds();
  scene_ = std::make_unique<DressingScene>(scenario_.scene);
  BimanualConfig bc = scenario_.controller;
  bc.calibration = scene_->model().calibration;
  bc.estimator.Q_diag = estimatorWeights(scenario_, scene_->model());
  controller_ =
      std::make_unique<BimanualController>(bc, scene_->initialPostureD(), scene_->stateI());
  controller_->setDressingTarget(toCartesianTarget(scene_->stateD()));
  gripper_ = pandaGripperPrimitives(0.0);
  rng_.seed(scenario_.scene.seed * 0x9E3779B97F4A7C15ULL + 17);
  if (scene_->cloth())
    grasped0_ = static_cast<int>(scene_->cloth()->graspedNodes().size());
  const DressingFrame f0 = makeDressingFrame(scene_->model().W_posture0, kUpW);
  s_he_ = f0.d1 / f0.length;
  s_es_ = (f0.d1 + f0.r * f0.arc_angle) / f0.length;
  W_p_gripper_prev_ = scene_->robotD().tcpPoseW().translation();
  last_cmd_.estimate = scene_->initialPostureD();
  last_cmd_.psi_estimate = elbowAngle(last_cmd_.estimate);
  last_out_.x_target = toCartesianTarget(scene_->stateD()).position;
  sample();
}

Episode::~Episode() = default;

ArmPosture Episode::estimateWorld() const {
  return transformPosture(scenario_.scene.W_T_B_D, last_cmd_.estimate);
}

void Episode::event(const std::string& type, const std::string& detail, double value) {
  result_.events.push_back({scene_->time(), type, detail, value});
}

PolicyInput Episode::policyInput(const BimanualCommand& cmd) const {
  PolicyInput in;
  in.posture_estimate = scenario_.posture_source == PostureSource::estimated
                            ? cmd.estimate
                            : scene_->groundTruthIn(scenario_.scene.W_T_B_D);
  in.t = scene_->time();
  in.dt = scenario_.scene.dt;
  const RobotState& state_D = scene_->stateD();
  const Eigen::Map<const Eigen::Matrix4d> T(state_D.O_T_EE.data());
  in.x_gripper = T.block<3, 1>(0, 3);
  in.q_gripper = Eigen::Quaterniond(T.block<3, 3>(0, 0)).normalized();
  return in;
}

bool Episode::vetLookahead(const PolicyInput& in) {
  const Eigen::Isometry3d& W_T_B = scenario_.scene.W_T_B_D;
  std::unique_ptr<DressingPolicy> ahead = policy_->clone();
  PolicyInput x = in;
  x.dt = kRolloutDt;
  const int n =
      std::max(1, static_cast<int>(std::lround(scenario_.outcome.lookahead_s / kRolloutDt)));
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(static_cast<std::size_t>(n) + 1);
  poses.push_back(scene_->robotD().tcpPoseW());
  lookahead_W_.clear();
  for (int i = 0; i < n; ++i) {
    x.t += kRolloutDt;
    const PolicyOutput o = ahead->step(x);
    if (!o.x_target.allFinite() || !o.q_target.coeffs().allFinite()) {
      finish(Outcome::physics_failure, "policy: non-finite target in the look-ahead");
      return false;
    }
    poses.push_back(W_T_B * pose(o.x_target, o.q_target));
    lookahead_W_.push_back(poses.back().translation());
    if (o.converged)
      break;
  }
  TrajectoryCheckConfig cc;
  cc.margin = scenario_.outcome.lookahead_margin_m;
  cc.waypoint_dt = kRolloutDt;
  const ArmPosture W_arm = transformPosture(W_T_B, in.posture_estimate);
  const TrajectoryCheck check =
      checkTrajectory(W_arm, scenario_.scene.arm_body.radii, gripper_, poses, cc);
  if (!check.collides)
    return true;
  event("lookahead_veto",
        "FCL: the planned path comes within " + fmt(cc.margin, 3) + " m of the estimated " +
            std::string(armPartName(check.at_contact.arm_part)) + " in " + fmt(check.time, 2) +
            " s",
        check.time);
  finish(Outcome::collision, "look-ahead vetoed before execution: the path would touch the " +
                                 std::string(armPartName(check.at_contact.arm_part)));
  return false;
}

bool Episode::step() {
  if (done())
    return false;
  const OutcomeConfig& oc = scenario_.outcome;
  const double dt = scenario_.scene.dt;

  // sense (with measurement noise on the hand, if configured) -> control
  RobotState state_I = scene_->stateI();
  if (scenario_.hand_position_noise > 0.0) {
    std::normal_distribution<double> n(0.0, scenario_.hand_position_noise);
    for (int i = 12; i < 15; ++i)
      state_I.O_T_EE[static_cast<std::size_t>(i)] += n(rng_);
  }
  last_cmd_ = controller_->update(state_I, scene_->stateD(), dt);

  // the dressing policy, from start_delay_s on
  if (!dressing_ && scene_->time() + 1e-12 >= scenario_.limits.start_delay_s) {
    const PolicyInput in = policyInput(last_cmd_);
    policy_->reset(in);
    dressing_ = true;
    best_s_ring_ = -1e9;
    t_best_s_ring_ = scene_->time();
    event("dressing_start", "policy " + policy_->name() + " starts");
    // the full plan on the initial estimate, for the pictures
    std::unique_ptr<DressingPolicy> plan = policy_->clone();
    PolicyInput x = in;
    x.dt = kRolloutDt;
    for (int i = 0; i < static_cast<int>(scenario_.limits.duration_s / kRolloutDt); ++i) {
      x.t += kRolloutDt;
      const PolicyOutput o = plan->step(x);
      result_.W_planned.push_back(scenario_.scene.W_T_B_D * o.x_target);
      if (o.converged)
        break;
    }
  }
  if (dressing_) {
    const PolicyInput in = policyInput(last_cmd_);
    if (oc.lookahead_s > 0.0 &&
        (t_last_vet_ < 0.0 || scene_->time() - t_last_vet_ >= oc.lookahead_interval_s - 1e-12)) {
      t_last_vet_ = scene_->time();
      if (!vetLookahead(in))
        return false;
    }
    last_out_ = policy_->step(in);
    if (!last_out_.x_target.allFinite() || !last_out_.q_target.coeffs().allFinite()) {
      finish(Outcome::physics_failure, "policy: non-finite target");
      return false;
    }
    controller_->setDressingTarget({last_out_.x_target, last_out_.q_target});
    if (last_out_.converged && !converged_) {
      converged_ = true;
      t_converged_ = scene_->time();
      event("policy_converged", "the policy reached its goal, s = " + fmt(last_out_.s),
            last_out_.s);
    }
  }

  // actuate -> advance
  const SceneTickReport r = scene_->step({last_cmd_.tau_I, last_cmd_.tau_D});
  result_.metrics.cloth_steps += r.cloth_steps;
  f_arm_lp_ += (dt / scenario_.scene.cloth_on_arm_filter_tau) * (r.cloth.W_f_arm - f_arm_lp_);
  if (scene_->failed()) {
    finish(Outcome::physics_failure, scene_->failureReason());
    return false;
  }

  // grasp: every release is an event; losing slip_fraction of the grasp ends the episode
  if (const ClothWorld* cloth = scene_->cloth()) {
    const auto& slips = cloth->slipEvents();
    if (slips.size() > slips_seen_) {
      if (slips_seen_ == 0)
        event("slip_start",
              "first node slipped: pull " + fmt(slips.front().pull, 2) + " N > limit " +
                  fmt(slips.front().limit, 2) + " N",
              slips.front().pull);
      slips_seen_ = slips.size();
    }
    const int left = static_cast<int>(cloth->graspedNodes().size());
    if (grasped0_ > 0 && left <= (1.0 - oc.slip_fraction) * grasped0_) {
      event("slip",
            std::to_string(grasped0_ - left) + " of " + std::to_string(grasped0_) +
                " grasped nodes lost",
            slips.empty() ? 0.0 : slips.back().pull);
      finish(Outcome::slip, "the cloth slipped from the gripper (" +
                                std::to_string(grasped0_ - left) + " of " +
                                std::to_string(grasped0_) + " nodes released)");
      return false;
    }
  }

  const double t = scene_->time();
  if (t - t_last_sample_ >= oc.sample_interval_s - 1e-9) {
    sample();
    const EpisodeSample& s = result_.samples.back();
    // executed collision
    if (s.clearance < -oc.collision_depth_m) {
      event("collision", "gripper " + fmt(-s.clearance * 1000.0, 1) + " mm inside the arm",
            s.clearance);
      finish(Outcome::collision,
             "the gripper hit the arm (" + fmt(-s.clearance * 1000.0, 1) + " mm deep)");
      return false;
    }
    // elbow passage: the ring centroid crosses the middle of the elbow arc
    const DressingFrame& f = sample_frame_;
    const double he = f.d1 / f.length;
    const double es = (f.d1 + f.r * f.arc_angle) / f.length;
    if (!elbow_passed_ && s.s_ring >= 0.5 * (he + es)) {
      elbow_passed_ = true;
      result_.metrics.psi_at_elbow_passage_deg = s.psi / kDeg;
      event("elbow_passage", "ring centroid at the elbow, psi = " + fmt(s.psi / kDeg, 1) + " deg",
            s.psi);
    }
    // success, held
    if (s.s_ring_max >= oc.success_progress && s.s_ring_min >= es &&
        std::abs(s.winding) >= oc.min_winding) {
      if (t_success_since_ < 0.0)
        t_success_since_ = t;
      if (t - t_success_since_ >= oc.success_hold_s - 1e-9) {
        finish(Outcome::success, "the armscye encircles the upper arm at the shoulder (ring s " +
                                     fmt(s.s_ring_min) + " .. " + fmt(s.s_ring_max) + ")");
        return false;
      }
    } else {
      t_success_since_ = -1.0;
    }
    // stall at the elbow
    if (dressing_) {
      if (s.s_ring > best_s_ring_ + oc.stall_progress) {
        best_s_ring_ = s.s_ring;
        t_best_s_ring_ = t;
      }
      const bool at_elbow = s.s_ring >= he - oc.elbow_margin && s.s_ring <= es + oc.elbow_margin;
      const bool pulling = converged_ || s.s_policy - s.s_ring > 0.1;
      if (at_elbow && pulling && t - t_best_s_ring_ >= oc.stall_time_s) {
        finish(Outcome::stuck_at_elbow, "no ring progress for " + fmt(t - t_best_s_ring_, 1) +
                                            " s at the elbow (s = " + fmt(s.s_ring) + ")");
        return false;
      }
      if (converged_ && t - t_converged_ >= scenario_.limits.settle_s - 1e-9) {
        if (at_elbow)
          finish(Outcome::stuck_at_elbow,
                 "the policy finished with the ring at the elbow (s = " + fmt(s.s_ring) + ")");
        else
          finish(Outcome::stopped_short, "the policy finished with the ring at s = " +
                                             fmt(s.s_ring) + ", winding " + fmt(s.winding, 2));
        return false;
      }
    }
  }
  if (t >= scenario_.limits.duration_s - 1e-9) {
    finish(Outcome::timeout, "time limit " + fmt(scenario_.limits.duration_s, 1) + " s reached");
    return false;
  }
  return true;
}

void Episode::sample() {
  EpisodeSample s;
  const DressingScene& sc = *scene_;
  s.t = sc.time();
  t_last_sample_ = s.t;
  s.s_policy = dressing_ ? last_out_.s : 0.0;
  const ArmPosture& P = sc.groundTruth();
  sample_frame_ = makeDressingFrame(P, kUpW);
  const DressingFrame& f = sample_frame_;
  if (const ClothWorld* cloth = sc.cloth()) {
    const RingProgress rp = ringProgress(f, cloth->nodePositions(), cloth->armscyeRing());
    s.s_ring = rp.s_centroid;
    s.s_ring_min = rp.s_min;
    s.s_ring_max = rp.s_max;
    s.winding = rp.winding;
    s.grasped_nodes = static_cast<int>(cloth->graspedNodes().size());
  }
  s.psi = elbowAngle(P);
  s.psi_estimate = last_cmd_.psi_estimate;
  const ArmPosture est = estimateWorld();
  s.W_p_elbow_estimate = est.p_e;
  s.W_p_elbow = P.p_e;
  s.estimator_error = (est.p_e - P.p_e).norm();
  s.pull = sc.lastReport().cloth.pull_filtered;
  s.contact_nodes = sc.lastReport().cloth.contact_nodes;
  s.force_on_arm = f_arm_lp_.norm();
  const Eigen::Isometry3d W_T_EE = sc.robotD().tcpPoseW();
  s.clearance = clearance(P, scenario_.scene.arm_body.radii, gripper_, W_T_EE).distance;
  s.W_p_gripper = W_T_EE.translation();
  s.W_p_target = scenario_.scene.W_T_B_D * last_out_.x_target;

  EpisodeMetrics& m = result_.metrics;
  if (result_.samples.empty()) {
    m.psi_initial_deg = s.psi / kDeg;
    m.min_clearance_m = s.clearance;
  }
  m.estimator_error_max_m = std::max(m.estimator_error_max_m, s.estimator_error);
  error_sum_ += s.estimator_error;
  ++error_n_;
  m.peak_pull_N = std::max(m.peak_pull_N, s.pull);
  m.peak_force_on_arm_N = std::max(m.peak_force_on_arm_N, s.force_on_arm);
  m.min_clearance_m = std::min(m.min_clearance_m, s.clearance);
  m.progress_max = result_.samples.empty() ? s.s_ring : std::max(m.progress_max, s.s_ring);
  m.path_length_m += (s.W_p_gripper - W_p_gripper_prev_).norm();
  W_p_gripper_prev_ = s.W_p_gripper;
  result_.samples.push_back(s);
}

void Episode::finish(Outcome outcome, const std::string& detail) {
  if (done())
    return;
  sample();
  result_.outcome = outcome;
  result_.detail = detail;
  EpisodeMetrics& m = result_.metrics;
  const EpisodeSample& s = result_.samples.back();
  m.progress_final = s.s_ring;
  m.progress_min_final = s.s_ring_min;
  m.winding_final = s.winding;
  m.psi_final_deg = s.psi / kDeg;
  m.estimator_error_avg_m = error_n_ > 0 ? error_sum_ / static_cast<double>(error_n_) : 0.0;
  m.policy_progress_final = s.s_policy;
  m.sim_time_s = scene_->time();
  m.wall_time_s = wallSeconds() - wall_start_;
  result_.state_hash = scene_->stateHash();
  event("end", outcomeName(outcome) + ": " + detail);
}

const EpisodeResult& Episode::run() {
  while (step()) {
  }
  return result_;
}

}  // namespace armscye
