// The episode's judge: a pure function from what was observed to an outcome label. It sees only
// numbers (the ring's progress and winding, the gripper's clearance, the grasp, the policy's
// phase, the time), never the physics, so it is unit-tested on hand-made observations.
//
// Labels, checked in this order each tick (the first that applies ends the episode):
//   slip             the gripper lost slip_fraction of the nodes it grasped;
//   collision        the executed gripper went deeper than collision_depth_m into the true arm;
//   success          the armscye encircles the upper arm at the shoulder, held for
//                    success_hold_s: |winding| >= min_winding, every ring node past the elbow
//                    arc (s_ring_min >= the arc's end) and the ring's leading node at
//                    s_ring_max >= success_progress. (The gripper holds the ring's top, so the
//                    centroid trails the leading node by about the ring's radius.)
//   stuck_at_elbow   the ring made no progress (< stall_progress) for stall_time_s while the
//                    gripper led it, with the ring centroid at the elbow (between the elbow
//                    arc's ends, +- elbow_margin) — or the same position when the policy had
//                    converged and settle_s passed;
//   stopped_short    the policy converged, settle_s passed, and none of the above;
//   timeout          duration_s reached first.
// The ring measures are checked only on ticks with a new sample; slip and the time limit on
// every tick. (physics_failure and a look-ahead veto come from the loop, not from the judge.)
#pragma once

#include <string>
#include <vector>

#include "controllers/dressing_coordinate.hpp"
#include "engine/episode/episode_result.hpp"
#include "engine/episode/scenario.hpp"

namespace armscye {

/// What the judge remembers between ticks. Reset with judgeStart when dressing starts.
struct JudgeState {
  bool elbow_passed = false;
  double best_s_ring = -1e9;      ///< best ring-centroid progress while dressing [-]
  double t_best_s_ring = 0.0;     ///< when it was reached [s]
  double t_success_since = -1.0;  ///< success condition held since [s]; -1: not now
};

/// One tick as the judge sees it.
struct JudgeObservation {
  double t = 0.0;                         ///< time after the tick [s]
  const EpisodeSample* sample = nullptr;  ///< the tick's new sample, if one was taken
  ElbowArcProgress arc;                   ///< the elbow arc on the true posture of that sample
  int grasped_initial = 0;                ///< nodes grasped at the start
  int grasped_now = 0;                    ///< nodes still grasped
  double last_slip_pull_N = 0.0;          ///< pull at the latest release [N]; 0 if none
  bool dressing = false;                  ///< the policy has started
  bool converged = false;                 ///< the policy has reported convergence
  double t_converged = 0.0;               ///< when [s]
};

/// The judge's answer for one tick: an outcome (running: none yet) and the events it saw.
struct Verdict {
  Outcome outcome = Outcome::running;
  std::string detail;                ///< why the label was given
  std::vector<EpisodeEvent> events;  ///< slip, collision, elbow_passage
};

/// Resets the stall clock when the policy starts at time t.
void judgeStart(JudgeState& state, double t);

/// Judges one tick. Allocation free unless it returns a label or an event.
Verdict judge(const OutcomeConfig& outcome, const EpisodeLimits& limits, JudgeState& state,
              const JudgeObservation& observation);

}  // namespace armscye
