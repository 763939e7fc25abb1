// The analysis of a convergence study in the cloth's discretisation (node count, cloth step,
// position iterations): the continuous outcome metrics of one fixed set of episodes at every
// value of an axis, each value's deviation from the finest value's (the converged answer), and
// the coarsest value from which every finer value stays within a tolerance stated beforehand.
// Pure functions: armscye-convergence runs the episodes, this decides what they show.
//
// Why the criterion is "from here on every finer value agrees" and not "this value agrees": a
// coarse discretisation can land on the finest answer by chance while the values between them
// do not; a converged quantity stays put once the resolution is fine enough. The outcome labels
// are not part of the criterion: a label flips on a threshold (10 cm seam gap, 6 cm elbow
// region), so two settings a millimetre apart on either side of it differ in label and agree in
// every number; they are listed beside the numbers instead.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace armscye {

/// The continuous outcome metrics of one episode that the criterion compares.
struct ConvergenceMetrics {
  bool ran = false;                ///< false: crashed or not built (no metrics)
  double whole_arm_ratio = 0.0;    ///< dressed share of the arm from the hand [0, 1]
  double upper_arm_ratio = 0.0;    ///< dressed share of the upper arm [0, 1]
  double seam_gap_m = 0.0;         ///< opening to the shoulder along the arm [m]
  double progress = 0.0;           ///< ring centroid's final progress [0, 1]
  double penetration_max_m = 0.0;  ///< deepest cloth node inside the body [m]
};

/// How far a setting's metric may lie from the converged answer and still count as converged.
/// The defaults, against the mannequin arm (upper arm 0.253 m, forearm 0.264 m):
///   seam gap 1 cm: a tenth of the success margin (10 cm from the shoulder) and a sixth of the
///     elbow region (6 cm), below the default garment's grid (mean edge 18 mm at 1250 nodes);
///   whole-arm ratio 0.05: 2.6 cm along the 0.517 m arm, about one and a half grid cells;
///   upper-arm ratio 0.05: 1.3 cm of the upper arm, the seam-gap tolerance on that segment;
///   progress 0.05: the same share of the progress curve (hand 0, shoulder 1);
///   penetration 2 mm: half the cloth's 4 mm collision margin, well below the 5 mm the judge
///     calls a collision.
struct ConvergenceTolerance {
  double whole_arm_ratio = 0.05;  ///< [-]
  double upper_arm_ratio = 0.05;  ///< [-]
  double seam_gap_m = 0.01;       ///< [m]
  double progress = 0.05;         ///< [-]
  double penetration_m = 0.002;   ///< [m]
};

/// The largest |setting - reference| of each metric over the episodes (episode i against
/// episode i).
struct ConvergenceDeviation {
  bool all_ran = false;  ///< every episode ran at both settings (else the numbers are NaN)
  double whole_arm_ratio = 0.0;
  double upper_arm_ratio = 0.0;
  double seam_gap_m = 0.0;
  double progress = 0.0;
  double penetration_m = 0.0;
};

/// Deviation of `setting` from `reference`, the same episodes in the same order. Throws
/// std::invalid_argument on different or zero episode counts.
ConvergenceDeviation deviationFrom(const std::vector<ConvergenceMetrics>& setting,
                                   const std::vector<ConvergenceMetrics>& reference);

/// Names of the metrics outside the tolerance ("seam_gap_m", ...); {"not_run"} when an
/// episode did not run. Empty: within.
std::vector<std::string> metricsOutside(const ConvergenceDeviation& d,
                                        const ConvergenceTolerance& tolerance);

/// The largest deviation / tolerance over the metrics (1 = on the tolerance); NaN when an
/// episode did not run.
double worstRelativeDeviation(const ConvergenceDeviation& d, const ConvergenceTolerance& tolerance);

/// A deviation read from perturbed trials, with its sampling error. The same episodes run under
/// the same K perturbation draws at both settings, so trial k's difference (setting - reference)
/// is one sample of what the discretisation changes, the draw's own effect cancelled (common
/// random numbers): the spread of the differences, not of the outcomes, sets the error.
struct PairedDeviation {
  /// |mean difference| per metric, the largest over the episodes (deviationFrom on the means)
  ConvergenceDeviation deviation;
  /// per metric, of the episode that sets `deviation`: the half-width of the Student t 95 %
  /// interval of its mean difference, t_{0.975, K-1} sd / sqrt(K)
  ConvergenceDeviation half_width;
};

/// `setting[e][k]` and `reference[e][k]`: episode e under draw k at each setting. Throws
/// std::invalid_argument on different or zero episode counts, different trial counts or fewer
/// than two trials (no interval). A trial that did not run: all_ran false and NaN numbers.
PairedDeviation pairedDeviationFrom(const std::vector<std::vector<ConvergenceMetrics>>& setting,
                                    const std::vector<std::vector<ConvergenceMetrics>>& reference);

/// What the trials can tell of one setting against the tolerance.
enum class TrialVerdict {
  within,     ///< every metric's 95 % interval lies inside its tolerance
  outside,    ///< some metric's interval lies wholly beyond its tolerance
  undecided,  ///< neither: the trials cannot tell, more would
  not_run,    ///< a trial did not run
};

TrialVerdict trialVerdict(const PairedDeviation& d, const ConvergenceTolerance& tolerance = {});

/// "within", "outside", "undecided", "not_run".
std::string trialVerdictName(TrialVerdict v);

/// One axis judged: the finest value is the last one (values ordered coarse to fine).
struct AxisVerdict {
  std::vector<ConvergenceDeviation> deviations;  ///< per value, from the last (finest) one
  std::vector<bool> within;                      ///< per value: within the tolerance
  /// The coarsest value from which every finer value is within the tolerance (the last one at
  /// worst; nullopt when the finest itself did not run every episode).
  std::optional<std::size_t> converged_from;
};

/// Judges the values of one axis, `episodes[k]` the metrics of value k (coarse to fine), all
/// with the same episodes. Throws std::invalid_argument on no values or different episode
/// counts.
AxisVerdict judgeAxis(const std::vector<std::vector<ConvergenceMetrics>>& episodes,
                      const ConvergenceTolerance& tolerance = {});

/// The cheapest setting within the tolerance of the converged answer: among the settings whose
/// deviation (from the reference, the finest setting) is within `tolerance`, the one of least
/// `cost` (first on ties; NaN costs never win). nullopt when none is within. Throws
/// std::invalid_argument on different counts.
std::optional<std::size_t> cheapestWithin(const std::vector<ConvergenceDeviation>& deviations,
                                          const std::vector<double>& cost,
                                          const ConvergenceTolerance& tolerance = {});

}  // namespace armscye
