// Initial configuration (DESIGN §4.9): fibers at their equilibrium shape, uniform random centres
// in the box and uniform random orientations, without overlap (every gap h > 0).
#pragma once

#include <cstdint>

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

// Deterministic for a given seed. Throws std::runtime_error, naming the fiber that could not be
// placed and what to change, when the concentration cannot be reached by random insertion.
State random_suspension(const Params& P, std::uint64_t seed);

// Small portable generator (SplitMix64): the same stream on every platform and standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : x_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (x_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal();                                                           // N(0, 1)
  Quat rotation();  // uniform on SO(3)

 private:
  std::uint64_t x_;
};

}  // namespace flocsim
