// Test support for the impedance and stretch tests and benchmark: random but valid
// libfranka-shaped states packed by explicit index (independently of the controllers'
// Eigen::Map views), and, where ARMSCYE_DEFINE_COUNTING_ALLOCATOR is defined before the
// include (one translation unit per executable), a counting global allocator.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "controllers/arm_model.hpp"
#include "controllers/cartesian_impedance.hpp"
#include "controllers/robot_state.hpp"

#if defined(ARMSCYE_DEFINE_COUNTING_ALLOCATOR)
// Counting allocator (this executable only), to prove update() never allocates: operator new
// is replaced, and outside sanitizer builds malloc/calloc/realloc are interposed too, since
// Eigen's dynamic-size storage calls malloc directly.
inline std::atomic<long> g_allocations{0};

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ARMSCYE_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(ARMSCYE_ASAN)
#define ARMSCYE_COUNT_MALLOC 0  // ASan owns malloc and operator new: nothing is counted
#else
#define ARMSCYE_COUNT_MALLOC 1
extern "C" {
// glibc's own entry points, under the names glibc exports them by.
// NOLINTBEGIN(bugprone-reserved-identifier,readability-identifier-naming)
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
// NOLINTEND(bugprone-reserved-identifier,readability-identifier-naming)
void* malloc(std::size_t n) noexcept {
  ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) noexcept {
  ++g_allocations;
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) noexcept {
  ++g_allocations;
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  ++g_allocations;
  return __libc_memalign(a, n);
}
}
#endif

// The replacements pair malloc with free; GCC cannot see that through the inlined calls.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#include "test/nothrow_new.hpp"
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
#endif  // ARMSCYE_DEFINE_COUNTING_ALLOCATOR

namespace armscye::test {

inline constexpr double kPi = 3.14159265358979323846;

// Packs matrices into libfranka's column-major arrays by explicit index, independently of the
// controller's Eigen::Map views.
inline void packJacobian(const Jacobian6x7& J, RobotState& s) {
  for (int c = 0; c < 7; ++c) {
    for (int r = 0; r < 6; ++r) {
      s.zero_jacobian[c * 6 + r] = J(r, c);
    }
  }
}
inline void packMass(const Matrix7d& M, RobotState& s) {
  for (int c = 0; c < 7; ++c) {
    for (int r = 0; r < 7; ++r) {
      s.mass[c * 7 + r] = M(r, c);
    }
  }
}
inline void packPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, RobotState& s) {
  s.O_T_EE.fill(0.0);
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      s.O_T_EE[c * 4 + r] = R(r, c);
    }
  }
  s.O_T_EE[12] = p.x();
  s.O_T_EE[13] = p.y();
  s.O_T_EE[14] = p.z();
  s.O_T_EE[15] = 1.0;
}
inline Jacobian6x7 jacobianOf(const RobotState& s) {
  Jacobian6x7 J;
  for (int c = 0; c < 7; ++c) {
    for (int r = 0; r < 6; ++r) {
      J(r, c) = s.zero_jacobian[c * 6 + r];
    }
  }
  return J;
}
inline Matrix7d massOf(const RobotState& s) {
  Matrix7d M;
  for (int c = 0; c < 7; ++c) {
    for (int r = 0; r < 7; ++r) {
      M(r, c) = s.mass[c * 7 + r];
    }
  }
  return M;
}
inline Vector7d vec(const std::array<double, 7>& a) {
  return Vector7d(a.data());
}

struct Random {
  std::mt19937 rng;
  explicit Random(unsigned seed) : rng(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  Eigen::Vector3d vector3(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  Eigen::Quaterniond rotation() {
    Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    return q.normalized();
  }
  Eigen::Vector3d unit() { return vector3(1.0).normalized(); }
  template <int R, int C>
  Eigen::Matrix<double, R, C> matrix() {
    Eigen::Matrix<double, R, C> m;
    for (int c = 0; c < C; ++c) {
      for (int row = 0; row < R; ++row) {
        m(row, c) = uniform(-1, 1);
      }
    }
    return m;
  }
};

// A random but valid state: full-rank 6x7 Jacobian, SPD mass matrix, rotation in O_T_EE.
inline RobotState randomState(Random& r) {
  RobotState s;
  for (int i = 0; i < 7; ++i) {
    s.q[i] = r.uniform(-1.5, 1.5);
    s.dq[i] = r.uniform(-0.5, 0.5);
    s.coriolis[i] = r.uniform(-0.3, 0.3);
    s.gravity[i] = r.uniform(-20, 20);
    s.tau_J_d[i] = r.uniform(-5, 5);
  }
  Jacobian6x7 J;
  for (int c = 0; c < 7; ++c) {
    for (int row = 0; row < 6; ++row) {
      J(row, c) = r.uniform(-0.8, 0.8);
    }
  }
  packJacobian(J, s);
  Matrix7d A;
  for (int c = 0; c < 7; ++c) {
    for (int row = 0; row < 7; ++row) {
      A(row, c) = r.uniform(-0.5, 0.5);
    }
  }
  packMass(A * A.transpose() + 0.2 * Matrix7d::Identity(), s);
  packPose(r.rotation().toRotationMatrix(), r.vector3(0.6), s);
  return s;
}

// A random valid state (full-rank Jacobian, SPD mass) at rest in its commanded torque, its end
// effector at p with the base frame's orientation.
inline RobotState restingStateAt(Random& r, const Eigen::Vector3d& p) {
  RobotState s = randomState(r);
  s.tau_J_d.fill(0.0);
  s.O_T_EE = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, p.x(), p.y(), p.z(), 1};
  return s;
}

// The mannequin's arm (Table III: 25.3 cm upper arm, 26.4 cm forearm) at a 100 deg elbow,
// in a horizontal plane.
inline ArmPosture mannequinPosture() {
  ArmPosture p;
  p.p_s = {0.6, 0.4, 0.5};
  p.p_e = p.p_s + Eigen::Vector3d(0.0, -0.253, 0.0);
  const double bend = kPi - 100.0 * kPi / 180.0;
  p.p_h = p.p_e + 0.264 * Eigen::Vector3d(-std::sin(bend), -std::cos(bend), 0.0);
  return p;
}

}  // namespace armscye::test
