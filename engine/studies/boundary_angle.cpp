#include "engine/studies/boundary_angle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "engine/studies/outcome_statistics.hpp"

namespace armscye {

namespace {

void check(const std::vector<AngleTrials>& angles, const BoundaryAngleConfig& config) {
  if (config.resamples < 1)
    throw std::invalid_argument("boundaryAngle: resamples must be >= 1");
  if (!(config.level > 0.0 && config.level < 1.0))
    throw std::invalid_argument("boundaryAngle: level must be in (0, 1)");
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const AngleTrials& a = angles[i];
    if (a.stretched.empty() || a.stretched.size() != a.unstretched.size())
      throw std::invalid_argument("boundaryAngle: angle " + std::to_string(a.psi_deg) +
                                  " needs as many stretched as unstretched trials, at least one");
    if (i > 0 && !(a.psi_deg > angles[i - 1].psi_deg))
      throw std::invalid_argument("boundaryAngle: the angles must be strictly increasing");
  }
}

// Successes per angle of both conditions: (stretched, unstretched).
struct Counts {
  std::vector<int> st, un;
};

std::optional<std::size_t> indexOf(const Counts& c) {
  // Walk down from the largest angle: psi* is just above the largest angle that fails.
  std::optional<std::size_t> first_ok;
  for (std::size_t k = c.st.size(); k-- > 0;) {
    if (c.un[k] < c.st[k])
      return first_ok;
    first_ok = k;
  }
  return first_ok;
}

Counts countsOf(const std::vector<AngleTrials>& angles) {
  Counts c;
  for (const AngleTrials& a : angles) {
    c.st.push_back(static_cast<int>(std::count(a.stretched.begin(), a.stretched.end(), true)));
    c.un.push_back(static_cast<int>(std::count(a.unstretched.begin(), a.unstretched.end(), true)));
  }
  return c;
}

}  // namespace

std::optional<std::size_t> boundaryAngleIndex(const std::vector<AngleTrials>& angles) {
  check(angles, {});
  return indexOf(countsOf(angles));
}

BoundaryAngle boundaryAngle(const std::vector<AngleTrials>& angles,
                            const BoundaryAngleConfig& config) {
  check(angles, config);
  BoundaryAngle b;
  b.resamples = config.resamples;
  const std::optional<std::size_t> k = indexOf(countsOf(angles));
  if (k) {
    b.psi_deg = angles[*k].psi_deg;
    b.at_range_start = *k == 0;
  }
  std::mt19937_64 rng(config.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> reached;
  Counts c;
  c.st.resize(angles.size());
  c.un.resize(angles.size());
  for (int r = 0; r < config.resamples; ++r) {
    for (std::size_t i = 0; i < angles.size(); ++i) {
      const std::size_t n = angles[i].stretched.size();
      c.st[i] = c.un[i] = 0;
      for (std::size_t t = 0; t < n; ++t) {  // a pair drawn whole: the draw pairs them
        const std::size_t j =
            std::min(n - 1, static_cast<std::size_t>(unit(rng) * static_cast<double>(n)));
        c.st[i] += angles[i].stretched[j] ? 1 : 0;
        c.un[i] += angles[i].unstretched[j] ? 1 : 0;
      }
    }
    if (const std::optional<std::size_t> kr = indexOf(c))
      reached.push_back(angles[*kr].psi_deg);
  }
  b.share_reached = static_cast<double>(reached.size()) / static_cast<double>(config.resamples);
  b.low_deg = b.high_deg = std::numeric_limits<double>::quiet_NaN();
  if (!angles.empty() && b.share_reached >= 0.5) {
    b.low_deg = linearQuantile(reached, 0.5 * (1.0 - config.level));
    b.high_deg = linearQuantile(reached, 0.5 * (1.0 + config.level));
  }
  return b;
}

}  // namespace armscye
