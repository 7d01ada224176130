// Stateless random numbers: a value is a hash of what it belongs to (a frame number, a ground
// cell, a sample index), so it does not depend on how many were drawn before (determinism
// whatever the order of the queries).
#pragma once

#include <cmath>
#include <cstdint>

#include "monoquad/common/constants.h"

namespace monoquad {
namespace sim {

// splitmix64.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline double unitOf(std::uint64_t h) { return (h >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)

// Standard normal from two hash values (Box-Muller).
inline double normalOf(std::uint64_t a, std::uint64_t b) {
  const double u1 = 1.0 - unitOf(a);  // (0, 1]
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * common::kPi * unitOf(b));
}

}  // namespace sim
}  // namespace monoquad
