#include "engine/episode/sleeve_coverage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace armscye {
namespace {

// Newell's normal of a closed polygon: twice its vector area; zero for a degenerate one.
Eigen::Vector3d newellNormal(const std::vector<Eigen::Vector3d>& loop) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  const std::size_t k = loop.size();
  for (std::size_t i = 0; i < k; ++i)
    n += loop[i].cross(loop[(i + 1) % k]);
  return n;
}

struct Crossing {
  bool inside = false;  ///< in the ring's polygon and wound round by the ring
  double lambda = 0.0;  ///< along the axis from the elbow [m]
  Eigen::Vector3d W_p = Eigen::Vector3d::Zero();
};

// Where the line p_e + lambda u meets the plane (c, n), and whether the ring encircles it there.
Crossing crossAxis(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& n, const Eigen::Vector3d& p_e, const Eigen::Vector3d& u,
                   double min_winding) {
  Crossing x;
  const double nu = n.dot(u);
  if (std::abs(nu) < 1e-6)  // the axis lies in the opening's plane
    return x;
  x.lambda = n.dot(c - p_e) / nu;
  x.W_p = p_e + x.lambda * u;
  x.inside = std::abs(windingNumber(loop, x.W_p, n)) >= 0.5 &&
             std::abs(windingNumber(loop, p_e, u)) >= min_winding;
  return x;
}

// Distance from x to the segment a-b.
double segmentDistance(const Eigen::Vector3d& x, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((x - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (x - (a + t * ab)).norm();
}

}  // namespace

double windingNumber(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& axis) {
  if (loop.size() < 3)
    return 0.0;
  const Eigen::Vector3d a = axis.normalized();
  Eigen::Vector3d b1 = a.unitOrthogonal();
  const Eigen::Vector3d b2 = a.cross(b1);
  double sum = 0.0;
  double prev = 0.0;
  bool have_prev = false;
  double first = 0.0;
  for (const Eigen::Vector3d& x : loop) {
    const Eigen::Vector3d u = x - origin;
    const double ang = std::atan2(u.dot(b2), u.dot(b1));
    if (!have_prev) {
      first = ang;
      have_prev = true;
    } else {
      sum += std::remainder(ang - prev, 2.0 * std::numbers::pi);
    }
    prev = ang;
  }
  sum += std::remainder(first - prev, 2.0 * std::numbers::pi);
  return sum / (2.0 * std::numbers::pi);
}

SleeveCoverage sleeveCoverage(const ArmPosture& P, const std::vector<Eigen::Vector3d>& loop,
                              double min_winding) {
  SleeveCoverage out;
  const double l_u = (P.p_s - P.p_e).norm();
  const double l_f = (P.p_h - P.p_e).norm();
  out.seam_gap_m = l_u + l_f;
  out.W_p_crossing = P.p_h;
  if (loop.size() < 3 || l_u <= 0.0 || l_f <= 0.0)
    return out;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : loop)
    c += x;
  c /= static_cast<double>(loop.size());
  out.W_c_ring = c;
  const Eigen::Vector3d n_raw = newellNormal(loop);
  if (n_raw.norm() < 1e-12)
    return out;
  const Eigen::Vector3d n = n_raw.normalized();
  out.W_n_ring = n;
  const Eigen::Vector3d u = (P.p_s - P.p_e) / l_u;  // elbow -> shoulder
  const Eigen::Vector3d f = (P.p_h - P.p_e) / l_f;  // elbow -> hand

  double d = 0.0;
  Eigen::Vector3d W_p = P.p_h;
  const Crossing up = crossAxis(loop, c, n, P.p_e, u, min_winding);
  const Crossing fore =
      up.inside && up.lambda >= 0.0 ? Crossing{} : crossAxis(loop, c, n, P.p_e, f, min_winding);
  if (up.inside && up.lambda >= 0.0) {  // on the upper arm, or past the shoulder
    d = up.lambda;
    W_p = up.W_p;
    out.on_upper_arm = true;
  } else if (fore.inside && fore.lambda <= l_f) {  // on the forearm (at the elbow if above it)
    d = fore.lambda > 0.0 ? -fore.lambda : 0.0;
    W_p = fore.W_p;
  } else if (up.inside && up.lambda >= -l_f) {  // round the bend, just below the elbow
    d = 0.0;
    W_p = up.W_p;
  } else {
    return out;  // encircles neither segment: nothing dressed
  }
  out.encircles = true;
  out.from_elbow_m = d;
  out.W_p_crossing = W_p;
  out.upper_arm_ratio = std::clamp(d / l_u, 0.0, 1.0);
  out.whole_arm_ratio = (l_f + std::clamp(d, -l_f, l_u)) / (l_f + l_u);
  out.seam_gap_m = l_u - d;
  return out;
}

SleeveCoverage sleeveCoverage(const ArmPosture& W_posture,
                              const std::vector<Eigen::Vector3d>& nodes,
                              const std::vector<int>& ring, double min_winding,
                              std::vector<Eigen::Vector3d>& scratch) {
  scratch.clear();
  for (int v : ring)
    scratch.push_back(nodes[static_cast<std::size_t>(v)]);
  return sleeveCoverage(W_posture, scratch, min_winding);
}

WindowedSpeed::WindowedSpeed(double window_s, double sample_interval_s) : window_s_(window_s) {
  // room for every sample of the window and the one just before it
  const auto n =
      static_cast<std::size_t>(std::ceil(window_s / std::max(sample_interval_s, 1e-6) - 1e-9) + 2);
  t_.assign(n, 0.0);
  p_.assign(n, Eigen::Vector3d::Zero());
}

double WindowedSpeed::update(double t, const Eigen::Vector3d& p) {
  const std::size_t n = t_.size();
  if (count_ > 0 && t - t_[(next_ + n - 1) % n] <= 1e-9)
    return speed_;
  t_[next_] = t;
  p_[next_] = p;
  next_ = (next_ + 1) % n;
  count_ = std::min(count_ + 1, n);
  // the newest sample at least window_s older than this one, else the oldest kept
  std::size_t ref = (next_ + n - count_) % n;
  for (std::size_t k = 2; k <= count_; ++k) {
    const std::size_t i = (next_ + n - k) % n;
    if (t - t_[i] >= window_s_ - 1e-9) {
      ref = i;
      break;
    }
  }
  const double dt = t - t_[ref];
  speed_ = dt > 1e-9 ? (p - p_[ref]).norm() / dt : 0.0;
  return speed_;
}

double armPenetration(const ArmPosture& P, const ArmRadii& r, const Eigen::Vector3d& x) {
  const double l_f = (P.p_h - P.p_e).norm();
  const Eigen::Vector3d hand =
      l_f > 0.0 ? Eigen::Vector3d(P.p_h + r.hand_offset * (P.p_h - P.p_e) / l_f) : P.p_h;
  double depth = 0.0;
  depth = std::max(depth, r.upper_arm - segmentDistance(x, P.p_s, P.p_e));
  depth = std::max(depth, r.forearm - segmentDistance(x, P.p_e, P.p_h));
  depth = std::max(depth, r.shoulder - (x - P.p_s).norm());
  depth = std::max(depth, r.elbow - (x - P.p_e).norm());
  depth = std::max(depth, r.hand - (x - hand).norm());
  return depth;
}

void PenetrationHistogram::add(double depth_m) {
  if (!(depth_m > 0.0))
    return;
  const int bin = std::min(kBins - 1, static_cast<int>(depth_m / kBin_m));
  ++bins_[static_cast<std::size_t>(bin)];
  ++n_;
  max_m_ = std::max(max_m_, depth_m);
}

double PenetrationHistogram::quantile_m(double q) const {
  if (n_ == 0)
    return 0.0;
  // the smallest bin whose cumulative count reaches ceil(q n)
  const auto need = static_cast<long long>(std::ceil(std::clamp(q, 0.0, 1.0) * n_));
  long long sum = 0;
  for (int i = 0; i < kBins; ++i) {
    sum += bins_[static_cast<std::size_t>(i)];
    if (sum >= std::max(need, 1LL))  // the last bin holds everything deeper: its top is the max
      return i == kBins - 1 ? max_m_ : std::min(max_m_, (i + 1) * kBin_m);
  }
  return max_m_;
}

double recordPenetration(const ArmPosture& W_posture, const ArmRadii& radii,
                         const std::vector<Eigen::Vector3d>& nodes,
                         PenetrationHistogram& histogram) {
  double worst = 0.0;
  for (const Eigen::Vector3d& x : nodes) {
    const double depth = armPenetration(W_posture, radii, x);
    if (depth > 0.0) {
      histogram.add(depth);
      worst = std::max(worst, depth);
    }
  }
  return worst;
}

}  // namespace armscye
