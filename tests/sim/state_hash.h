// FNV-1a hashes of a simulation's state, for the determinism tests (the recorded hashes depend on
// exactly these bytes: change them only with the hashes).
#pragma once

#include <cstdint>
#include <cstddef>

#include "sim/simulation.h"

namespace dda::testing {

/// Folds the bytes of n doubles into FNV-1a hash h.
inline void fnv_doubles(std::uint64_t& h, const double* p, size_t n) {
  const unsigned char* b = reinterpret_cast<const unsigned char*>(p);
  for (size_t k = 0; k < n * sizeof(double); ++k) {
    h ^= b[k];
    h *= 1099511628211ull;
  }
}

/// Every block's vertices, velocity and accumulated stress.
inline std::uint64_t state_hash(const Simulation& sim) {
  std::uint64_t h = 1469598103934665603ull;
  for (const BlockState& b : sim.blocks()) {
    for (const Vec3& v : b.shape.vertices) fnv_doubles(h, v.data(), 3);
    fnv_doubles(h, b.velocity.data(), 12);
    fnv_doubles(h, b.stress.data(), 6);
  }
  return h;
}

}  // namespace dda::testing
