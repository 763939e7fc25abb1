#include "engine/episode/judge.hpp"

#include <cmath>

#include "engine/io/number_text.hpp"

namespace armscye {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Verdict label(Outcome outcome, std::string detail, std::vector<EpisodeEvent> events = {}) {
  Verdict v;
  v.outcome = outcome;
  v.detail = std::move(detail);
  v.events = std::move(events);
  return v;
}

std::string cm(double m) {
  return fixedText(m * 100.0, 1) + " cm";
}

// The ring measures of one sample: collision, elbow passage and stall, rest after convergence.
Verdict judgeSample(const OutcomeConfig& oc, const EpisodeLimits& limits, JudgeState& st,
                    const JudgeObservation& ob) {
  const EpisodeSample& s = *ob.sample;
  const double t = ob.t;
  Verdict v;
  // executed collision
  if (s.clearance < -oc.collision_depth_m) {
    const std::string depth = fixedText(-s.clearance * 1000.0, 1);
    return label(
        Outcome::collision, "the gripper hit the arm (" + depth + " mm deep)",
        {{t, "collision", "gripper " + depth + " mm inside the arm", -s.clearance * 1000.0, "mm"}});
  }
  // elbow passage: the ring centroid crosses the middle of the elbow arc
  if (!st.elbow_passed && s.s_ring >= ob.arc.middle()) {
    st.elbow_passed = true;
    v.events.push_back({t, "elbow_passage",
                        "ring centroid at the elbow, psi = " + fixedText(s.psi / kDeg, 1) + " deg",
                        s.psi / kDeg, "deg"});
  }
  if (!ob.dressing)
    return v;
  // a stall at the elbow while the gripper leads the ring: reported once
  if (s.s_ring > st.best_s_ring + oc.stall_progress) {
    st.best_s_ring = s.s_ring;
    st.t_best_s_ring = t;
  }
  const bool at_elbow =
      s.s_ring >= ob.arc.s_begin - oc.elbow_margin && s.s_ring <= ob.arc.s_end + oc.elbow_margin;
  const bool pulling = ob.converged || s.s_policy - s.s_ring > 0.1;
  if (!st.elbow_stall_reported && at_elbow && pulling && t - st.t_best_s_ring >= oc.stall_time_s) {
    st.elbow_stall_reported = true;
    v.events.push_back({t, "elbow_stall",
                        "no ring progress for " + fixedText(t - st.t_best_s_ring, 1) +
                            " s at the elbow (s = " + fixedText(s.s_ring) + ")",
                        s.s_ring, "1"});
  }
  if (!ob.converged || t < ob.t_converged - 1e-9)
    return v;
  // after convergence: wait for rest, at most settle_max_s
  if (s.ring_speed_mps < oc.rest_speed_mps) {
    if (st.t_quiet_since < 0.0)
      st.t_quiet_since = t;
  } else {
    st.t_quiet_since = -1.0;
  }
  const bool rest = st.t_quiet_since >= 0.0 && t - st.t_quiet_since >= oc.rest_hold_s - 1e-9;
  const bool capped = t - ob.t_converged >= limits.settle_max_s - 1e-9;
  if (!rest && !capped)
    return v;
  Verdict l = labelFromCoverage(oc, s);
  l.events = std::move(v.events);
  if (rest) {
    l.at_rest = true;
    l.t_rest_s = st.t_quiet_since;
    l.detail = "at rest " + fixedText(st.t_quiet_since - ob.t_converged, 2) +
               " s after the policy converged: " + l.detail;
  } else {
    l.not_at_rest = true;
    const std::string now = st.t_quiet_since >= 0.0
                                ? "quiet for " + fixedText(t - st.t_quiet_since, 2) + " of " +
                                      fixedText(oc.rest_hold_s, 2) + " s"
                                : "ring " + fixedText(s.ring_speed_mps * 1000.0, 1) + " mm/s";
    l.detail = "not at rest " + fixedText(limits.settle_max_s, 1) +
               " s after the policy converged (" + now + "): " + l.detail;
  }
  return l;
}

}  // namespace

void judgeStart(JudgeState& state, double t) {
  state.best_s_ring = -1e9;
  state.t_best_s_ring = t;
  state.t_quiet_since = -1.0;
}

Verdict labelFromCoverage(const OutcomeConfig& oc, const EpisodeSample& s) {
  const std::string ratios = "upper-arm ratio " + fixedText(s.upper_arm_ratio, 2) +
                             ", whole-arm ratio " + fixedText(s.whole_arm_ratio, 2);
  if (!s.encircles)
    return label(Outcome::stopped_short,
                 "the opening does not encircle the arm (winding " + fixedText(s.winding, 2) + ")");
  if (s.seam_gap_m <= oc.success_seam_gap_m)
    return label(Outcome::success, "the opening encircles the upper arm " +
                                       (s.seam_gap_m >= 0.0 ? cm(s.seam_gap_m) + " from"
                                                            : cm(-s.seam_gap_m) + " past") +
                                       " the shoulder (" + ratios + ")");
  if (std::abs(s.from_elbow_m) <= oc.elbow_region_m)
    return label(Outcome::stuck_at_elbow,
                 "the opening rests at the elbow, " + cm(std::abs(s.from_elbow_m)) +
                     (s.from_elbow_m >= 0.0 ? " above" : " below") + " it (" + ratios + ")");
  return label(Outcome::stopped_short, std::string("the opening rests on the ") +
                                           (s.from_elbow_m > 0.0 ? "upper arm" : "forearm") + ", " +
                                           cm(s.seam_gap_m) + " from the shoulder (" + ratios +
                                           ")");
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
                 {{ob.t, "slip", lost + " grasped nodes lost", ob.last_slip_pull_N, "N"}});
  }
  Verdict v;
  if (ob.sample) {
    v = judgeSample(outcome, limits, state, ob);
    if (v.outcome != Outcome::running)
      return v;
  }
  if (ob.t >= limits.duration_s - 1e-9) {
    const EpisodeSample* s = ob.sample ? ob.sample : ob.latest;
    if (ob.converged && s) {
      Verdict l = labelFromCoverage(outcome, *s);
      l.events = std::move(v.events);
      l.not_at_rest = true;
      l.detail = "time limit " + fixedText(limits.duration_s, 1) +
                 " s reached before the cloth came to rest: " + l.detail;
      return l;
    }
    v.outcome = Outcome::timeout;
    v.detail = "time limit " + fixedText(limits.duration_s, 1) + " s reached";
  }
  return v;
}

}  // namespace armscye
