#include "metrics/structure_factor.h"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace flocsim {

Vec3 lattice_wave_vector(const LeesEdwardsBox& box, int n1, int n2, int n3) {
  const double unit = 2.0 * std::numbers::pi / box.side;
  return unit * Vec3(n1, n2, n3 - n1 * box.offset / box.side);
}

double structure_factor(std::span<const Vec3> centers, const Vec3& k) {
  if (centers.empty()) throw std::invalid_argument("structure_factor: no centres");
  double re = 0.0, im = 0.0;
  for (const Vec3& r : centers) {
    const double phase = k.dot(r);
    re += std::cos(phase);
    im += std::sin(phase);
  }
  return (re * re + im * im) / static_cast<double>(centers.size());
}

LowestModes lowest_modes(std::span<const Vec3> centers, const LeesEdwardsBox& box) {
  const int n3_flow = static_cast<int>(std::lround(box.offset / box.side));
  const std::array<Vec3, 3> k = {lattice_wave_vector(box, 1, 0, n3_flow),
                                 lattice_wave_vector(box, 0, 1, 0),
                                 lattice_wave_vector(box, 0, 0, 1)};
  LowestModes m;
  for (int a = 0; a < 3; ++a) {
    m.S[a] = structure_factor(centers, k[a]);
    m.k_side[a] = k[a].norm() * box.side / (2.0 * std::numbers::pi);
  }
  return m;
}

}  // namespace flocsim
