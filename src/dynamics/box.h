// Lees–Edwards periodic box (DESIGN §4.8): cube [0, side)^3, flow x, gradient z, vorticity y.
// The z+ image is shifted by delta = (gamma mod 1) side in x and moves at +side in x.
#pragma once

#include <cmath>
#include <cstdint>

#include "model/state.h"

namespace flocsim {

// std::round (halves away from zero), inline: the baseline x86-64 build calls libm for
// std::round, which was 2.4 % of a floc step in the minimum images. The same value, signed zeros
// included, for every x: below 2^52 the truncation is exact and so is x - t; above, x is an
// integer already (or not finite) and std::round is called.
inline double round_half_away(double x) {
  if (!(std::abs(x) < 0x1p52)) return std::round(x);
  const double t = std::copysign(static_cast<double>(static_cast<std::int64_t>(x)), x);
  const double fraction = x - t;
  return fraction >= 0.5 ? t + 1.0 : fraction <= -0.5 ? t - 1.0 : t;
}

struct LeesEdwardsBox {
  double side = 1.0;    // [b]
  double offset = 0.0;  // delta: x shift of the z+ image [b], in [0, side)
  double shear_rate = 1.0;  // [gammadot]: 0 for a quiescent (plain periodic) box

  // Box at time t (strain units of the reference gammadot).
  static LeesEdwardsBox at_strain(double side, double t, double shear_rate = 1.0) {
    const double gamma = shear_rate * t;
    return {side, (gamma - std::floor(gamma)) * side, shear_rate};
  }

  // Minimum-image separation: d - nz (delta, 0, side) - (mx side, my side, 0) for integers
  // nz, mx, my. `nz` receives the number of z images crossed.
  Vec3 minimum_image(Vec3 d, int* nz = nullptr) const {
    const double kz = images(d.z());
    d.x() -= kz * offset;
    d.z() -= kz * side;
    d.x() -= side * images(d.x());
    d.y() -= side * images(d.y());
    if (nz) *nz = static_cast<int>(kz);
    return d;
  }

  // round(x / side): the number of boxes to take off x. Most separations that the contact search
  // and the metrics ask about are well inside a box, where the quotient rounds to a zero of x's
  // sign; that is returned without the division (the same double, so every result is the same
  // bit for bit).
  double images(double x) const {
    if (std::abs(x) < 0.25 * side) return std::copysign(0.0, x);
    return round_half_away(x / side);
  }

  // Every image of the separation d (crossing nz z images) within `reach` of the origin:
  // d - k (delta, 0, side) - (m side, p side, 0) for integers k, m, p, each passed to
  // f(image, nz + k) in increasing (k, p, m). Where 2 reach < side there is at most one, the
  // minimum image; beyond, a segment longer than half the box can meet another through two
  // images at once (a one-segment fiber of length L in a box of 1.5 L).
  template <class F>
  void for_each_image(const Vec3& d, int nz, double reach, F&& f) const {
    const auto first = [&](double x) { return static_cast<int>(std::ceil((x - reach) / side)); };
    const auto last = [&](double x) { return static_cast<int>(std::floor((x + reach) / side)); };
    const double reach2 = reach * reach;
    for (int k = first(d.z()), k_end = last(d.z()); k <= k_end; ++k) {
      const double z = d.z() - k * side, x0 = d.x() - k * offset;
      for (int p = first(d.y()), p_end = last(d.y()); p <= p_end; ++p) {
        const double y = d.y() - p * side;
        for (int m = first(x0), m_end = last(x0); m <= m_end; ++m) {
          const Vec3 image(x0 - m * side, y, z);
          if (image.squaredNorm() <= reach2) f(image, nz + k);
        }
      }
    }
  }

  // Velocity that the minimum-image convention adds to a relative velocity when the
  // separation crossed `nz` z images (in units of gammadot b): -nz * side in x.
  Vec3 image_velocity(int nz) const { return Vec3(-nz * side * shear_rate, 0.0, 0.0); }

  // Shift that brings point c into [0, side)^3 (apply to every segment of the fiber).
  Vec3 wrap_shift(const Vec3& c) const {
    Vec3 s = Vec3::Zero();
    const double kz = std::floor(c.z() / side);
    s.z() = -kz * side;
    s.x() = -kz * offset;
    const double x = c.x() + s.x();
    s.x() -= side * std::floor(x / side);
    s.y() = -side * std::floor(c.y() / side);
    return s;
  }
};

// Keeps every fiber whole and moves it by a lattice shift when its centre of mass leaves the box.
void wrap_fibers(const LeesEdwardsBox& box, State& s);

}  // namespace flocsim
