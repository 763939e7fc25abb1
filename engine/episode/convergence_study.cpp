#include "engine/episode/convergence_study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace armscye {

ConvergenceDeviation deviationFrom(const std::vector<ConvergenceMetrics>& setting,
                                   const std::vector<ConvergenceMetrics>& reference) {
  if (setting.empty() || setting.size() != reference.size())
    throw std::invalid_argument("deviationFrom: " + std::to_string(setting.size()) +
                                " episodes against " + std::to_string(reference.size()) +
                                ", expected the same non-zero count");
  ConvergenceDeviation d;
  d.all_ran = std::all_of(setting.begin(), setting.end(), [](const auto& m) { return m.ran; }) &&
              std::all_of(reference.begin(), reference.end(), [](const auto& m) { return m.ran; });
  if (!d.all_ran) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    d.whole_arm_ratio = d.upper_arm_ratio = d.seam_gap_m = d.progress = d.penetration_m = nan;
    return d;
  }
  for (std::size_t i = 0; i < setting.size(); ++i) {
    const ConvergenceMetrics& a = setting[i];
    const ConvergenceMetrics& b = reference[i];
    d.whole_arm_ratio =
        std::max(d.whole_arm_ratio, std::abs(a.whole_arm_ratio - b.whole_arm_ratio));
    d.upper_arm_ratio =
        std::max(d.upper_arm_ratio, std::abs(a.upper_arm_ratio - b.upper_arm_ratio));
    d.seam_gap_m = std::max(d.seam_gap_m, std::abs(a.seam_gap_m - b.seam_gap_m));
    d.progress = std::max(d.progress, std::abs(a.progress - b.progress));
    d.penetration_m =
        std::max(d.penetration_m, std::abs(a.penetration_max_m - b.penetration_max_m));
  }
  return d;
}

namespace {

// (name, deviation, tolerance) of every metric, in report order.
struct Term {
  const char* name;
  double deviation;
  double tolerance;
};

std::vector<Term> terms(const ConvergenceDeviation& d, const ConvergenceTolerance& t) {
  return {{"whole_arm_ratio", d.whole_arm_ratio, t.whole_arm_ratio},
          {"upper_arm_ratio", d.upper_arm_ratio, t.upper_arm_ratio},
          {"seam_gap_m", d.seam_gap_m, t.seam_gap_m},
          {"progress", d.progress, t.progress},
          {"penetration_max_m", d.penetration_m, t.penetration_m}};
}

}  // namespace

std::vector<std::string> metricsOutside(const ConvergenceDeviation& d,
                                        const ConvergenceTolerance& tolerance) {
  if (!d.all_ran)
    return {"not_run"};
  std::vector<std::string> out;
  for (const Term& t : terms(d, tolerance))
    if (!(t.deviation <= t.tolerance))
      out.emplace_back(t.name);
  return out;
}

double worstRelativeDeviation(const ConvergenceDeviation& d,
                              const ConvergenceTolerance& tolerance) {
  if (!d.all_ran)
    return std::numeric_limits<double>::quiet_NaN();
  double worst = 0.0;
  for (const Term& t : terms(d, tolerance))
    worst = std::max(worst, t.deviation / t.tolerance);
  return worst;
}

AxisVerdict judgeAxis(const std::vector<std::vector<ConvergenceMetrics>>& episodes,
                      const ConvergenceTolerance& tolerance) {
  if (episodes.empty())
    throw std::invalid_argument("judgeAxis: no values");
  const std::vector<ConvergenceMetrics>& finest = episodes.back();
  AxisVerdict v;
  for (const auto& value : episodes) {
    v.deviations.push_back(deviationFrom(value, finest));
    v.within.push_back(metricsOutside(v.deviations.back(), tolerance).empty());
  }
  // Walk from the finest towards the coarse end while every value stays within.
  for (std::size_t k = episodes.size(); k-- > 0;) {
    if (!v.within[k])
      break;
    v.converged_from = k;
  }
  return v;
}

std::optional<std::size_t> cheapestWithin(const std::vector<ConvergenceDeviation>& deviations,
                                          const std::vector<double>& cost,
                                          const ConvergenceTolerance& tolerance) {
  if (deviations.size() != cost.size())
    throw std::invalid_argument("cheapestWithin: " + std::to_string(deviations.size()) +
                                " deviations against " + std::to_string(cost.size()) + " costs");
  std::optional<std::size_t> best;
  for (std::size_t k = 0; k < cost.size(); ++k) {
    if (!std::isfinite(cost[k]) || !metricsOutside(deviations[k], tolerance).empty())
      continue;
    if (!best || cost[k] < cost[*best])
      best = k;
  }
  return best;
}

}  // namespace armscye
