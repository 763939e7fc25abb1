// FNV-1a, 64 bit (Fowler, Noll, Vo): the project's one non-cryptographic hash, for state
// fingerprints (DressingScene::stateHash) and job IDs. Offset basis 14695981039346656037,
// prime 1099511628211.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace armscye {

inline constexpr std::uint64_t kFnv1aOffsetBasis = 14695981039346656037ULL;
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ULL;

/// Folds `n` bytes at `data` into the running hash `h` (start from kFnv1aOffsetBasis).
inline void fnv1aAppend(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnv1aPrime;
  }
}

/// FNV-1a 64 of a string.
inline std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = kFnv1aOffsetBasis;
  fnv1aAppend(h, s.data(), s.size());
  return h;
}

}  // namespace armscye
