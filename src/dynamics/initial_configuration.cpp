#include "dynamics/initial_configuration.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "dynamics/box.h"
#include "dynamics/segment_distance.h"
#include "model/fiber_geometry.h"

namespace flocsim {

double SplitMix64::normal() {
  // Box–Muller; 1 - u keeps the logarithm finite.
  const double u = 1.0 - uniform(), v = uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
}

Quat SplitMix64::rotation() {
  // A normalised 4D Gaussian is uniform on S^3, hence a uniform rotation.
  Quat q(normal(), normal(), normal(), normal());
  return q.normalized();
}

namespace {

// Random insertion of the paper's systems needs a few attempts per fiber (160 fibers at
// nL^3 = 20 place in milliseconds); a fiber still unplaced after this many means the box is
// jammed for random insertion, and failing here keeps the failure fast.
constexpr int kAttemptsPerFiber = 2000;

// True if segment `i` of `s` overlaps any earlier fiber or a non-adjacent segment of its own.
bool overlaps(const Params& P, const LeesEdwardsBox& box, const State& s, int fiber) {
  const int first = s.first_segment(fiber);
  const double reach = P.L + 2.0;  // centres of overlapping fibers are closer than this
  const Vec3 c = fiber_center(s, fiber);
  for (int i = first; i < first + P.N_seg; ++i) {
    const Vec3 p_i = axis(s.q[i]);
    for (int j = i + 2; j < first + P.N_seg; ++j) {
      const auto k = spherocylinder_contact(s.r[i], p_i, P.l, s.r[j], axis(s.q[j]), P.l);
      if (k.gap <= 0.0) return true;
    }
  }
  for (int f = 0; f < fiber; ++f) {
    if (box.minimum_image(fiber_center(s, f) - c).norm() > reach) continue;
    for (int i = first; i < first + P.N_seg; ++i) {
      const Vec3 p_i = axis(s.q[i]);
      for (int j = s.first_segment(f); j < s.first_segment(f) + P.N_seg; ++j) {
        const Vec3 rj = s.r[i] + box.minimum_image(s.r[j] - s.r[i]);
        const auto k = spherocylinder_contact(s.r[i], p_i, P.l, rj, axis(s.q[j]), P.l);
        if (k.gap <= 0.0) return true;
      }
    }
  }
  return false;
}

}  // namespace

State random_suspension(const Params& P, std::uint64_t seed) {
  SplitMix64 rng(seed);
  const LeesEdwardsBox box = LeesEdwardsBox::at_strain(P.box_side, 0.0);
  State s;
  s.segments_per_fiber = P.N_seg;
  s.r.reserve(static_cast<std::size_t>(P.N_fib) * P.N_seg);
  s.q.reserve(static_cast<std::size_t>(P.N_fib) * P.N_seg);
  for (int f = 0; f < P.N_fib; ++f) {
    bool placed = false;
    for (int attempt = 0; attempt < kAttemptsPerFiber && !placed; ++attempt) {
      const Vec3 centre(rng.uniform() * P.box_side, rng.uniform() * P.box_side,
                        rng.uniform() * P.box_side);
      append_equilibrium_fiber(P, centre, rng.rotation(), s);
      placed = !overlaps(P, box, s, f);
      if (!placed) {
        s.r.resize(s.r.size() - P.N_seg);
        s.q.resize(s.q.size() - P.N_seg);
      }
      if (!placed && f == 0 && attempt == 0) {
        // The first fiber meets only itself: a failure is the shape, not the concentration.
        State probe;
        probe.segments_per_fiber = P.N_seg;
        append_equilibrium_fiber(P, centre, Quat::Identity(), probe);
        if (overlaps(P, box, probe, 0))
          throw std::runtime_error(fmt::format(
              "the equilibrium shape overlaps itself (theta_eq = {}, phi_eq = {}, N_seg = {}): "
              "reduce fiber.theta_eq or change fiber.phi_eq",
              P.spec.theta_eq, P.spec.phi_eq, P.N_seg));
      }
    }
    if (!placed)
      throw std::runtime_error(fmt::format(
          "cannot place fiber {} of {} without overlap after {} random attempts "
          "(nL^3 = {:.4g}, box side {:.4g} L): lower suspension.concentration, raise "
          "suspension.box, or use a less curved shape",
          f + 1, P.N_fib, kAttemptsPerFiber, P.number_density * std::pow(P.L, 3),
          P.spec.box));
  }
  wrap_fibers(box, s);
  return s;
}

}  // namespace flocsim
