// Initial configuration (DESIGN §4.9): fibers at their equilibrium shape, uniform random centres
// in the box and uniform random orientations, without overlap (every gap h > 0); and the checks
// that a configuration given from outside (a file, the star floc) must pass.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

// Deterministic for a given seed. Throws std::runtime_error, naming the fiber that could not be
// placed and what to change, when the concentration cannot be reached by random insertion.
State random_suspension(const Params& P, std::uint64_t seed);

// A configuration that cannot start a run of `P`; what() says what is wrong (fiber, segment,
// value) and what is allowed, without naming where the configuration came from.
class ConfigurationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Joints of a given configuration must close to this fraction of l: far above the round-off of a
// trajectory's frames (~1e-13 l) and of a text file written with 6 digits, far below a segment
// of the wrong length or a fiber whose segments are not chained (~l).
inline constexpr double kConfigurationJointTolerance = 1e-3;  // [l]
// Pin joints: |e2_i . p_{i+1}| (the hinge constraint, Eq. 4) at most this.
inline constexpr double kConfigurationPinTolerance = 1e-3;
// Overlap: a surface gap h below -this [b]. Fibers that friction holds in a floc are pressed to
// h ~ 0 and below, where the repulsion F exp(-a h) is finite: the deepest gap of the Fig. 3(a)
// floc frame in tests/data/fig3a_floc_state.h5 is -0.089 b, and such frames must start a run.
// At h = -0.5 b the repulsion is e^10 = 2e4 times its value at contact, a state the dynamics does
// not reach; fibers placed through each other have h down to -2 b.
inline constexpr double kConfigurationOverlap = 0.5;

// Checks a configuration for a run of `P` (throws ConfigurationError at the first problem):
// N_seg segments per fiber and N_fib fibers; finite centres and unit quaternions; closed joints
// (segments chained with the half-length l, within kConfigurationJointTolerance l); pin joints
// satisfied; every fiber's centre of mass in the box [0, side)^3; no overlap (every gap between
// segments of different fibers, and between non-adjacent segments of one fiber, in the
// Lees–Edwards box at `strain`, h >= -kConfigurationOverlap).
void check_configuration(const Params& P, const State& s);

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
