#include "engine/studies/convergence_study.hpp"

#include "engine/studies/outcome_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace armscye {

namespace {

// Each metric of ConvergenceMetrics beside its field of ConvergenceDeviation.
struct MetricField {
  double ConvergenceMetrics::*metric;
  double ConvergenceDeviation::*deviation;
};
constexpr MetricField kFields[] = {
    {&ConvergenceMetrics::whole_arm_ratio, &ConvergenceDeviation::whole_arm_ratio},
    {&ConvergenceMetrics::upper_arm_ratio, &ConvergenceDeviation::upper_arm_ratio},
    {&ConvergenceMetrics::seam_gap_m, &ConvergenceDeviation::seam_gap_m},
    {&ConvergenceMetrics::progress, &ConvergenceDeviation::progress},
    {&ConvergenceMetrics::penetration_max_m, &ConvergenceDeviation::penetration_m},
};

bool allRan(const std::vector<ConvergenceMetrics>& episodes) {
  return std::all_of(episodes.begin(), episodes.end(), [](const auto& m) { return m.ran; });
}

}  // namespace

ConvergenceDeviation deviationFrom(const std::vector<ConvergenceMetrics>& setting,
                                   const std::vector<ConvergenceMetrics>& reference) {
  if (setting.empty() || setting.size() != reference.size())
    throw std::invalid_argument("deviationFrom: " + std::to_string(setting.size()) +
                                " episodes against " + std::to_string(reference.size()) +
                                ", expected the same non-zero count");
  ConvergenceDeviation d;
  d.all_ran = allRan(setting) && allRan(reference);
  for (const MetricField& f : kFields) {
    if (!d.all_ran) {
      d.*f.deviation = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    for (std::size_t i = 0; i < setting.size(); ++i)
      d.*f.deviation =
          std::max(d.*f.deviation, std::abs(setting[i].*f.metric - reference[i].*f.metric));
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

PairedDeviation pairedDeviationFrom(const std::vector<std::vector<ConvergenceMetrics>>& setting,
                                    const std::vector<std::vector<ConvergenceMetrics>>& reference) {
  if (setting.empty() || setting.size() != reference.size())
    throw std::invalid_argument("pairedDeviationFrom: " + std::to_string(setting.size()) +
                                " episodes against " + std::to_string(reference.size()) +
                                ", expected the same non-zero count");
  const std::size_t k = setting.front().size();
  for (std::size_t e = 0; e < setting.size(); ++e)
    if (setting[e].size() != k || reference[e].size() != k || k < 2)
      throw std::invalid_argument("pairedDeviationFrom: episode " + std::to_string(e) + " has " +
                                  std::to_string(setting[e].size()) + " trials against " +
                                  std::to_string(reference[e].size()) +
                                  ", expected the same count (at least 2, " + std::to_string(k) +
                                  " as episode 0) at both settings");
  PairedDeviation p;
  p.deviation.all_ran = p.half_width.all_ran =
      std::all_of(setting.begin(), setting.end(), allRan) &&
      std::all_of(reference.begin(), reference.end(), allRan);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const MetricField& f : kFields) {
    p.deviation.*f.deviation = p.half_width.*f.deviation = p.deviation.all_ran ? 0.0 : nan;
    if (!p.deviation.all_ran)
      continue;
    for (std::size_t e = 0; e < setting.size(); ++e) {
      std::vector<double> diff(k);
      for (std::size_t t = 0; t < k; ++t)
        diff[t] = setting[e][t].*f.metric - reference[e][t].*f.metric;
      const MeanInterval m = meanWithTInterval(diff);
      // Ties keep the first episode, as deviationFrom's max does.
      if (e == 0 || std::abs(m.mean) > p.deviation.*f.deviation) {
        p.deviation.*f.deviation = std::abs(m.mean);
        p.half_width.*f.deviation = 0.5 * (m.high - m.low);
      }
    }
  }
  return p;
}

TrialVerdict trialVerdict(const PairedDeviation& d, const ConvergenceTolerance& tolerance) {
  if (!d.deviation.all_ran)
    return TrialVerdict::not_run;
  const std::vector<Term> mean = terms(d.deviation, tolerance);
  const std::vector<Term> half = terms(d.half_width, tolerance);
  bool inside = true;
  for (std::size_t i = 0; i < mean.size(); ++i) {
    if (mean[i].deviation - half[i].deviation > mean[i].tolerance)
      return TrialVerdict::outside;
    inside = inside && mean[i].deviation + half[i].deviation <= mean[i].tolerance;
  }
  return inside ? TrialVerdict::within : TrialVerdict::undecided;
}

std::string trialVerdictName(TrialVerdict v) {
  switch (v) {
    case TrialVerdict::within:
      return "within";
    case TrialVerdict::outside:
      return "outside";
    case TrialVerdict::undecided:
      return "undecided";
    case TrialVerdict::not_run:
      break;
  }
  return "not_run";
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
