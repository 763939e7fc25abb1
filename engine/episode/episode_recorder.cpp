#include "engine/episode/episode_recorder.hpp"

#include <algorithm>
#include <cmath>

namespace armscye {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

}  // namespace

DressingFrame worldDressingFrame(const ArmPosture& W_posture) {
  return makeDressingFrame(W_posture, Eigen::Vector3d::UnitZ());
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

EpisodeRecorder::EpisodeRecorder(const Scenario& scenario)
    : radii_(scenario.scene.arm_body.radii),
      interval_s_(scenario.outcome.sample_interval_s),
      gripper_(pandaGripperPrimitives(0.0)),
      min_winding_(scenario.outcome.min_winding),
      ring_speed_(scenario.outcome.ring_speed_window_s, scenario.outcome.sample_interval_s),
      pull_(scenario.safety.pull_N),
      wrist_(scenario.safety.wrist_force_N),
      shoulder_(scenario.safety.shoulder_torque_Nm),
      elbow_(scenario.safety.elbow_torque_Nm) {}

bool EpisodeRecorder::due(double t) const {
  return t - t_last_ >= interval_s_ - 1e-9;
}

void EpisodeRecorder::recordCloth(const ClothWorld& cloth, const ArmPosture& P,
                                  const EpisodeResult& result, EpisodeSample& s) {
  const RingProgress rp = ringProgress(frame_, cloth.nodePositions(), cloth.armscyeRing());
  s.s_ring = rp.s_centroid;
  s.s_ring_min = rp.s_min;
  s.s_ring_max = rp.s_max;
  s.winding = rp.winding;
  s.grasped_nodes = static_cast<int>(cloth.graspedNodes().size());
  const SleeveCoverage cov =
      sleeveCoverage(P, cloth.nodePositions(), cloth.armscyeRing(), min_winding_, ring_scratch_);
  s.encircles = cov.encircles;
  s.upper_arm_ratio = cov.upper_arm_ratio;
  s.whole_arm_ratio = cov.whole_arm_ratio;
  s.seam_gap_m = cov.seam_gap_m;
  s.from_elbow_m = cov.from_elbow_m;
  s.W_c_ring = cov.W_c_ring;
  s.ring_speed_mps = ring_speed_.update(s.t, cov.W_c_ring);
  // the episode's last sample repeats the instant of the judge's: count its nodes once
  const bool repeat = !result.samples.empty() && s.t - result.samples.back().t <= 1e-9;
  if (repeat) {
    s.penetration_m = result.samples.back().penetration_m;
  } else {  // into the body the cloth touches (its proxies, torso included), not FCL's arm
    cloth.nodePenetrations(depths_);
    s.penetration_m = 0.0;
    for (const double d : depths_) {
      if (d > 0.0) {
        penetration_.add(d);
        s.penetration_m = std::max(s.penetration_m, d);
      }
    }
  }
}

const EpisodeSample& EpisodeRecorder::record(const DressingScene& scene,
                                             const ControlSnapshot& control,
                                             EpisodeResult& result) {
  EpisodeSample s;
  s.t = scene.time();
  t_last_ = s.t;
  s.s_policy = control.s_policy;
  const ArmPosture& P = scene.groundTruth();
  frame_ = worldDressingFrame(P);
  if (const ClothWorld* cloth = scene.cloth())
    recordCloth(*cloth, P, result, s);
  s.psi = elbowAngle(P);
  s.psi_estimate = control.psi_estimate;
  s.W_p_elbow_estimate = control.W_estimate.p_e;
  s.W_p_elbow = P.p_e;
  s.estimator_error = (control.W_estimate.p_e - P.p_e).norm();
  s.pull = scene.lastReport().cloth.pull_filtered;
  s.contact_nodes = scene.lastReport().cloth.contact_nodes;
  s.force_on_arm = control.W_f_arm.norm();
  s.W_f_arm = control.W_f_arm;
  s.W_f_pull = scene.lastReport().cloth.W_f_pull;
  s.W_p_shoulder = P.p_s;
  s.W_p_hand = P.p_h;
  const Eigen::Isometry3d W_T_EE = scene.robotD().tcpPoseW();
  s.clearance = clearance(P, radii_, gripper_, W_T_EE).distance;
  s.W_p_gripper = W_T_EE.translation();
  s.W_p_target = control.W_p_target;

  EpisodeMetrics& m = result.metrics;
  if (result.samples.empty()) {
    m.psi_initial_deg = s.psi / kDeg;
    m.min_clearance_m = s.clearance;
  }
  m.estimator_error_max_m = std::max(m.estimator_error_max_m, s.estimator_error);
  error_sum_ += s.estimator_error;
  ++error_n_;
  m.peak_pull_N = std::max(m.peak_pull_N, s.pull);
  m.grasp_lag_max_m = std::max(m.grasp_lag_max_m, scene.lastReport().cloth.grasp_lag);
  m.peak_force_on_arm_N = std::max(m.peak_force_on_arm_N, s.force_on_arm);
  m.min_clearance_m = std::min(m.min_clearance_m, s.clearance);
  m.progress_max = result.samples.empty() ? s.s_ring : std::max(m.progress_max, s.s_ring);
  if (have_prev_)
    m.path_length_m += (s.W_p_gripper - W_p_gripper_prev_).norm();
  W_p_gripper_prev_ = s.W_p_gripper;
  have_prev_ = true;
  if (t_converged_ >= 0.0) {
    for (std::size_t k = 0; k < kAfterConverged_s.size(); ++k) {
      CoverageSnapshot& snap = m.after_converged[k];
      if (snap.t_s < 0.0 && s.t >= t_converged_ + kAfterConverged_s[k] - 1e-9)
        snap = {s.t,          s.encircles,      s.upper_arm_ratio, s.whole_arm_ratio,
                s.seam_gap_m, s.ring_speed_mps, s.winding};
    }
  }
  result.samples.push_back(s);
  return recordSafety(scene, result.samples.back(), m);
}

EpisodeSample& EpisodeRecorder::recordSafety(const DressingScene& scene, EpisodeSample& s,
                                             EpisodeMetrics& m) {
  // what the person bears: the soft hand's last force, the arm's last external joint torque
  s.wrist_force_N = scene.lastReport().soft_hand.W_f_on_hand.norm();
  s.shoulder_torque_Nm = shoulderTorqueNm(scene.human().tau_ext);
  s.elbow_torque_Nm = elbowTorqueNm(scene.human().tau_ext);
  pull_.add(s.t, s.pull);
  wrist_.add(s.t, s.wrist_force_N);
  shoulder_.add(s.t, s.shoulder_torque_Nm);
  elbow_.add(s.t, s.elbow_torque_Nm);
  m.pull_time_above_s = pull_.timeAbove_s();
  m.peak_wrist_force_N = wrist_.peak();
  m.wrist_force_time_above_s = wrist_.timeAbove_s();
  m.peak_shoulder_torque_Nm = shoulder_.peak();
  m.shoulder_torque_time_above_s = shoulder_.timeAbove_s();
  m.peak_elbow_torque_Nm = elbow_.peak();
  m.elbow_torque_time_above_s = elbow_.timeAbove_s();
  return s;
}

void EpisodeRecorder::markConverged(double t) {
  t_converged_ = t;
}

void EpisodeRecorder::finish(const DressingScene& scene, EpisodeResult& result) const {
  EpisodeMetrics& m = result.metrics;
  const EpisodeSample& s = result.samples.back();
  m.progress_final = s.s_ring;
  m.progress_min_final = s.s_ring_min;
  m.winding_final = s.winding;
  m.psi_final_deg = s.psi / kDeg;
  m.estimator_error_avg_m = error_n_ > 0 ? error_sum_ / static_cast<double>(error_n_) : 0.0;
  m.policy_progress_final = s.s_policy;
  m.encircles_final = s.encircles;
  m.upper_arm_ratio_final = s.upper_arm_ratio;
  m.whole_arm_ratio_final = s.whole_arm_ratio;
  m.seam_gap_final_m = s.seam_gap_m;
  m.ring_speed_final_mps = s.ring_speed_mps;
  m.penetration_max_m = penetration_.max_m();
  m.penetration_p99_m = penetration_.quantile_m(0.99);
  if (t_converged_ >= 0.0) {
    m.gripper_path_end_gap_m = (s.W_p_gripper - s.W_p_target).norm();
    if (!result.W_planned.empty())
      m.path_end_shift_m = (s.W_p_target - result.W_planned.back()).norm();
  }
  m.sim_time_s = scene.time();
  result.state_hash = scene.stateHash();
}

}  // namespace armscye
