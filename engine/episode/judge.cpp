#include "engine/episode/judge.hpp"

#include <cmath>

#include "engine/io/number_text.hpp"

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Verdict label(Outcome outcome, std::string detail, std::vector<EpisodeEvent> events = {}) {
  return {outcome, std::move(detail), std::move(events)};
}

// The ring measures of one sample: collision, elbow passage, success, stall, settle.
Verdict judgeSample(const OutcomeConfig& oc, const EpisodeLimits& limits, JudgeState& st,
                    const JudgeObservation& ob) {
  const EpisodeSample& s = *ob.sample;
  const double t = ob.t;
  Verdict v;
  // executed collision
  if (s.clearance < -oc.collision_depth_m) {
    const std::string depth = fixedText(-s.clearance * 1000.0, 1);
    return label(Outcome::collision, "the gripper hit the arm (" + depth + " mm deep)",
                 {{t, "collision", "gripper " + depth + " mm inside the arm", s.clearance}});
  }
  // elbow passage: the ring centroid crosses the middle of the elbow arc
  const double he = ob.arc.s_begin;
  const double es = ob.arc.s_end;
  if (!st.elbow_passed && s.s_ring >= ob.arc.middle()) {
    st.elbow_passed = true;
    v.events.push_back({t, "elbow_passage",
                        "ring centroid at the elbow, psi = " + fixedText(s.psi / kDeg, 1) + " deg",
                        s.psi});
  }
  // success, held
  if (s.s_ring_max >= oc.success_progress && s.s_ring_min >= es &&
      std::abs(s.winding) >= oc.min_winding) {
    if (st.t_success_since < 0.0)
      st.t_success_since = t;
    if (t - st.t_success_since >= oc.success_hold_s - 1e-9) {
      v.outcome = Outcome::success;
      v.detail = "the armscye encircles the upper arm at the shoulder (ring s " +
                 fixedText(s.s_ring_min) + " .. " + fixedText(s.s_ring_max) + ")";
      return v;
    }
  } else {
    st.t_success_since = -1.0;
  }
  if (!ob.dressing)
    return v;
  // stall at the elbow, and the end of the settle time
  if (s.s_ring > st.best_s_ring + oc.stall_progress) {
    st.best_s_ring = s.s_ring;
    st.t_best_s_ring = t;
  }
  const bool at_elbow = s.s_ring >= he - oc.elbow_margin && s.s_ring <= es + oc.elbow_margin;
  const bool pulling = ob.converged || s.s_policy - s.s_ring > 0.1;
  if (at_elbow && pulling && t - st.t_best_s_ring >= oc.stall_time_s) {
    v.outcome = Outcome::stuck_at_elbow;
    v.detail = "no ring progress for " + fixedText(t - st.t_best_s_ring, 1) +
               " s at the elbow (s = " + fixedText(s.s_ring) + ")";
    return v;
  }
  if (ob.converged && t - ob.t_converged >= limits.settle_s - 1e-9) {
    if (at_elbow) {
      v.outcome = Outcome::stuck_at_elbow;
      v.detail = "the policy finished with the ring at the elbow (s = " + fixedText(s.s_ring) + ")";
    } else {
      v.outcome = Outcome::stopped_short;
      v.detail = "the policy finished with the ring at s = " + fixedText(s.s_ring) + ", winding " +
                 fixedText(s.winding, 2);
    }
  }
  return v;
}

}  // namespace

void judgeStart(JudgeState& state, double t) {
  state.best_s_ring = -1e9;
  state.t_best_s_ring = t;
}

Verdict judge(const OutcomeConfig& outcome, const EpisodeLimits& limits, JudgeState& state,
              const JudgeObservation& observation) {
  const JudgeObservation& ob = observation;
  // grasp: losing slip_fraction of the grasped nodes ends the episode
  if (ob.grasped_initial > 0 &&
      ob.grasped_now <= (1.0 - outcome.slip_fraction) * ob.grasped_initial) {
    const std::string lost = std::to_string(ob.grasped_initial - ob.grasped_now) + " of " +
                             std::to_string(ob.grasped_initial);
    return label(Outcome::slip, "the cloth slipped from the gripper (" + lost + " nodes released)",
                 {{ob.t, "slip", lost + " grasped nodes lost", ob.last_slip_pull_N}});
  }
  Verdict v;
  if (ob.sample) {
    v = judgeSample(outcome, limits, state, ob);
    if (v.outcome != Outcome::running)
      return v;
  }
  if (ob.t >= limits.duration_s - 1e-9) {
    v.outcome = Outcome::timeout;
    v.detail = "time limit " + fixedText(limits.duration_s, 1) + " s reached";
  }
  return v;
}

}  // namespace armscye
