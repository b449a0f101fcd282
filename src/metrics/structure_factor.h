// Structure factor of the fiber centres at the smallest wave numbers of the sheared box, the
// alternative to g(r) that the paper names (Sec. 3.1): a floc, or a slab of fibers, shows as
// S(k) >> 1 at the box's longest wavelengths, where an ideal gas gives 1 and g(0.01L) counts only
// a handful of pairs.
//
//   S(k) = |sum_j exp(i k . r_j)|^2 / N
//
// Only wave vectors of the Lees–Edwards image lattice make S independent of which image of each
// centre is used. The lattice is spanned by a1 = (s, 0, 0), a2 = (0, s, 0), a3 = (delta, 0, s)
// (flow x, vorticity y, gradient z; delta the box's offset), so its reciprocal vectors are
//
//   k(n1, n2, n3) = (2 pi / s) (n1, n2, n3 - n1 delta / s),   n integers.
#pragma once

#include <array>
#include <span>

#include "dynamics/box.h"
#include "model/state.h"

namespace flocsim {

// k(n1, n2, n3) of the box's image lattice [1/b].
Vec3 lattice_wave_vector(const LeesEdwardsBox& box, int n1, int n2, int n3);

// S(k) of the centres [b]. Throws std::invalid_argument for no centres.
double structure_factor(std::span<const Vec3> centers, const Vec3& k);

// S at the fundamental mode of each lattice direction: along the flow k(1, 0, n3) with n3 the
// integer nearest delta / s (the shortest such vector; its z part keeps it on the lattice as
// the box shears), along the vorticity k(0, 1, 0) and along the gradient k(0, 0, 1).
struct LowestModes {
  std::array<double, 3> S{};       // flow, vorticity, gradient
  std::array<double, 3> k_side{};  // |k| s / (2 pi) of each: 1 for the last two, 1..1.118 for flow
};
LowestModes lowest_modes(std::span<const Vec3> centers, const LeesEdwardsBox& box);

}  // namespace flocsim
