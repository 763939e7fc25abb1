// The boundary elbow angle psi*: the starting elbow angle from which on an arm that is not
// stretched is dressed as reliably as a stretched one. The paper leaves it open ("a thorough
// analysis over elbow angles"); armscye-coordination measures it and the coordination gate
// (CoordinationGate::psi_open_deg) can use it.
//
// Definition: the trials of both conditions are paired by draw at every grid angle. psi* is the
// smallest grid angle psi_k such that at every grid angle psi_j >= psi_k the unstretched arm has
// at least as many successes as the stretched one ("from here up the static arm does as well").
// When even the largest angle fails, psi* is not reached in the range. A first version pooled
// the successes over each tail of angles; it let the static arm's wins at one angle hide a clear
// loss at a smaller one (6 of 10 stretched against 0 of 10 static at 60 deg came out as psi* at
// or below 60), so each angle now stands on its own, and one unlucky trial at a large angle can
// move psi* up: its uncertainty is a percentile bootstrap that resamples the trial pairs within
// every angle, and the share of resamples in which psi* is reached at all.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace armscye {

/// One grid angle's paired trials: entry k of both vectors is trial k (the same draw).
struct AngleTrials {
  double psi_deg = 0.0;
  std::vector<bool> stretched;    ///< success per trial, the stretched (compliant) arm
  std::vector<bool> unstretched;  ///< success per trial, the static arm (no stretch)
};

struct BoundaryAngleConfig {
  int resamples = 2000;    ///< bootstrap resamples
  std::uint64_t seed = 1;  ///< bootstrap draw (deterministic)
  double level = 0.95;     ///< interval level
};

struct BoundaryAngle {
  std::optional<double> psi_deg;  ///< the point estimate; empty: not reached in the range
  bool at_range_start = false;    ///< every tail holds: psi* is at or below the first angle
  /// Percentile interval over the resamples in which psi* is reached [deg]; NaN when fewer
  /// than half of the resamples reach it (the interval would describe a minority).
  double low_deg = 0.0;
  double high_deg = 0.0;
  double share_reached = 0.0;  ///< fraction of the resamples in which psi* is reached
  int resamples = 0;
};

/// psi* of the definition above on the point estimates, with its bootstrap interval. The angles
/// must be strictly increasing, each with as many stretched as unstretched trials and at least
/// one (std::invalid_argument otherwise).
BoundaryAngle boundaryAngle(const std::vector<AngleTrials>& angles,
                            const BoundaryAngleConfig& config = {});

/// The point estimate alone (no bootstrap): the index into `angles` of psi*, or empty.
std::optional<std::size_t> boundaryAngleIndex(const std::vector<AngleTrials>& angles);

}  // namespace armscye
