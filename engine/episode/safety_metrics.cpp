#include "engine/episode/safety_metrics.hpp"

#include <algorithm>

namespace armscye {

void PeakAndTimeAbove::add(double t_s, double value) {
  peak_ = std::max(peak_, value);
  if (have_prev_ && t_s > t_prev_ && value > threshold_)
    time_above_s_ += t_s - t_prev_;
  if (!have_prev_ || t_s > t_prev_)
    t_prev_ = t_s;
  have_prev_ = true;
}

double shoulderTorqueNm(const Eigen::Vector4d& tau) {
  return std::hypot(tau[0], tau[1]);
}

double elbowTorqueNm(const Eigen::Vector4d& tau) {
  return std::hypot(tau[2], tau[3]);
}

}  // namespace armscye
