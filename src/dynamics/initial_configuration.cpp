#include "dynamics/initial_configuration.h"

#include <cmath>
#include <limits>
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

// Segments i and j, j's centre at r_j (an image of it next to i), and where a segment is longer than
// about half the box, at every other image of j that can touch i: the contact of the least gap
// (gap +inf where no image is within reach). The search finds contacts at every such image
// (NeighborSearch::find), so placement and configuration files must avoid overlaps at all.
SpherocylinderContact least_gap_contact(const Params& P, const LeesEdwardsBox& box,
                                        const State& s, int i, int j, const Vec3& r_j) {
  const Vec3 p_i = axis(s.q[i]), p_j = axis(s.q[j]);
  const double reach = 2.0 * P.l + 2.0;  // centres of overlapping segments are closer
  if (2.0 * reach < box.side) return spherocylinder_contact(s.r[i], p_i, P.l, r_j, p_j, P.l);
  SpherocylinderContact least;
  least.gap = std::numeric_limits<double>::infinity();
  box.for_each_image(box.minimum_image(r_j - s.r[i]), 0, reach, [&](const Vec3& image, int) {
    const auto k = spherocylinder_contact(s.r[i], p_i, P.l, s.r[i] + image, p_j, P.l);
    if (k.gap < least.gap) least = k;
  });
  return least;
}

// Whether some image of the separation d lies within `reach`. The minimum image, rounded z
// first, need not be the nearest where separations reach half the box (fibers of a small box).
bool any_image_within(const LeesEdwardsBox& box, const Vec3& d, double reach) {
  bool any = false;
  box.for_each_image(box.minimum_image(d), 0, reach, [&](const Vec3&, int) { any = true; });
  return any;
}

// True if segment `i` of `s` overlaps any earlier fiber or a non-adjacent segment of its own.
bool overlaps(const Params& P, const LeesEdwardsBox& box, const State& s, int fiber) {
  const int first = s.first_segment(fiber), end = s.end_segment(fiber);
  const double reach = P.longest_fiber() + 2.0;  // centres of overlapping fibers are closer
  const Vec3 c = fiber_center(s, fiber);
  for (int i = first; i < end; ++i) {
    for (int j = i + 2; j < end; ++j) {
      if (least_gap_contact(P, box, s, i, j, s.r[j]).gap <= 0.0) return true;
    }
  }
  for (int f = 0; f < fiber; ++f) {
    if (!any_image_within(box, fiber_center(s, f) - c, reach)) continue;
    for (int i = first; i < end; ++i) {
      for (int j = s.first_segment(f); j < s.end_segment(f); ++j) {
        const Vec3 r_j = s.r[i] + box.minimum_image(s.r[j] - s.r[i]);
        if (least_gap_contact(P, box, s, i, j, r_j).gap <= 0.0) return true;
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
  s.set_fiber_lengths(P.fiber_lengths());  // the whole layout; segments follow fiber by fiber
  s.r.reserve(static_cast<std::size_t>(P.total_segments()));
  s.q.reserve(static_cast<std::size_t>(P.total_segments()));
  for (int f = 0; f < P.N_fib; ++f) {
    const FiberClass& fiber_class = P.fiber(f);
    bool placed = false;
    for (int attempt = 0; attempt < kAttemptsPerFiber && !placed; ++attempt) {
      const Vec3 centre(rng.uniform() * P.box_side, rng.uniform() * P.box_side,
                        rng.uniform() * P.box_side);
      append_equilibrium_fiber(P, fiber_class, centre, rng.rotation(), s);
      placed = !overlaps(P, box, s, f);
      if (!placed) {
        s.r.resize(s.r.size() - fiber_class.N_seg);
        s.q.resize(s.q.size() - fiber_class.N_seg);
      }
      if (!placed && f == fiber_class.first_fiber && attempt == 0) {
        // A fiber alone meets only itself: a failure is the shape, not the concentration.
        State probe;
        probe.segments_per_fiber = fiber_class.N_seg;
        append_equilibrium_fiber(P, fiber_class, centre, Quat::Identity(), probe);
        if (overlaps(P, box, probe, 0))
          throw std::runtime_error(fmt::format(
              "the equilibrium shape overlaps itself (theta_eq = {}, phi_eq = {}, N_seg = {}): "
              "reduce {} or change {}",
              fiber_class.theta_eq, fiber_class.phi_eq, fiber_class.N_seg,
              P.polydisperse() ? "classes.theta_eq" : "fiber.theta_eq",
              P.polydisperse() ? "classes.phi_eq" : "fiber.phi_eq"));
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

namespace flocsim {

namespace {

std::string vec_text(const Vec3& v) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", v.x(), v.y(), v.z()); }

}  // namespace

void check_configuration(const Params& P, const State& s) {
  if (!P.polydisperse()) {
    if (s.segments_per_fiber != P.N_seg)
      throw ConfigurationError(fmt::format(
          "{} segments per fiber, the scene has fiber.segments = {}; allowed: fibers of "
          "fiber.segments segments",
          s.segments_per_fiber, P.N_seg));
    if (s.q.size() != s.r.size() || s.segments() % P.N_seg != 0)
      throw ConfigurationError(fmt::format(
          "{} segments, not a multiple of fiber.segments = {}; allowed: whole fibers",
          s.segments(), P.N_seg));
  }
  if (s.fibers() != P.N_fib)
    throw ConfigurationError(fmt::format("{} fibers where the run has N_fib = {}", s.fibers(),
                                         P.N_fib));
  if (s.q.size() != s.r.size() || s.fiber_lengths() != P.fiber_lengths()) {
    std::string counts;
    for (const FiberClass& c : P.classes)
      counts += fmt::format("{}{} of {} segments", counts.empty() ? "" : ", ", c.count, c.N_seg);
    throw ConfigurationError(fmt::format(
        "the fibers' segment counts are not those of the scene's [classes]; allowed: fibers in "
        "class order, {}",
        counts));
  }
  for (int i = 0; i < s.segments(); ++i) {
    if (!s.r[i].allFinite() || !s.q[i].coeffs().allFinite())
      throw ConfigurationError(fmt::format("fiber {}, segment {}: a position or orientation is "
                                           "not finite; allowed: finite numbers",
                                           s.fiber_of(i), i - s.first_segment(s.fiber_of(i))));
    if (!(std::abs(s.q[i].norm() - 1.0) <= 1e-9))
      throw ConfigurationError(fmt::format(
          "fiber {}, segment {}: quaternion norm {:.9g}; allowed: a unit quaternion (within 1e-9)",
          s.fiber_of(i), i - s.first_segment(s.fiber_of(i)), s.q[i].norm()));
  }
  for (int f = 0; f < s.fibers(); ++f) {
    const int first = s.first_segment(f);
    for (int i = first; i + 1 < s.end_segment(f); ++i) {
      const Vec3 p_i = axis(s.q[i]), p_next = axis(s.q[i + 1]);
      const double gap = (s.r[i] + P.l * p_i - s.r[i + 1] + P.l * p_next).norm();
      if (!(gap <= kConfigurationJointTolerance * P.l))
        throw ConfigurationError(fmt::format(
            "fiber {}: the joint between segments {} and {} is open by {:.4g} b: the segments "
            "are not chained end to end with half-length l = {:.6g} b (fiber.aspect_ratio / "
            "fiber.segments); allowed: r_i + l p_i = r_(i+1) - l p_(i+1) within {:g} l",
            f, i - first, i + 1 - first, gap, P.l, kConfigurationJointTolerance));
      if (P.spec.joint == JointType::pin) {
        const double hinge = (s.q[i] * Vec3::UnitY()).dot(p_next);
        if (!(std::abs(hinge) <= kConfigurationPinTolerance))
          throw ConfigurationError(fmt::format(
              "fiber {}: the pin joint between segments {} and {} is bent out of its hinge "
              "plane, e2_i . p_(i+1) = {:.4g}; allowed: |e2_i . p_(i+1)| <= {:g} (fiber.joint = "
              "\"pin\")",
              f, i - first, i + 1 - first, hinge, kConfigurationPinTolerance));
      }
    }
    const Vec3 c = fiber_center(s, f);
    const bool inside = (c.array() >= 0.0).all() && (c.array() < P.box_side).all();
    if (!inside)
      throw ConfigurationError(fmt::format(
          "fiber {}: its centre of mass {} b lies outside the box; allowed: centres of mass in "
          "[0, {:.6g})^3 b (the box side)",
          f, vec_text(c), P.box_side));
  }
  // Overlaps, in the box of the configuration's strain; fibers whose centres are farther apart
  // than L + 2b cannot touch.
  const LeesEdwardsBox box = LeesEdwardsBox::at_strain(P.box_side, s.strain, P.spec.shear_rate);
  std::vector<Vec3> centres(static_cast<std::size_t>(s.fibers()));
  for (int f = 0; f < s.fibers(); ++f) centres[static_cast<std::size_t>(f)] = fiber_center(s, f);
  const double reach = P.longest_fiber() + 2.0;
  const auto overlap = [&](int i, int j, const char* what) {
    const auto k = least_gap_contact(P, box, s, i, j, s.r[i] + box.minimum_image(s.r[j] - s.r[i]));
    if (!(k.gap >= -kConfigurationOverlap)) {
      const int fi = s.fiber_of(i), fj = s.fiber_of(j);
      throw ConfigurationError(fmt::format(
          "{}: segment {} of fiber {} and segment {} of fiber {} overlap (surface gap h = {:.4g} "
          "b at {} b); allowed: no overlap, h >= {:g} b",
          what, i - s.first_segment(fi), fi, j - s.first_segment(fj), fj, k.gap,
          vec_text(k.contact_point), -kConfigurationOverlap));
    }
  };
  for (int f = 0; f < s.fibers(); ++f) {
    const int first = s.first_segment(f), end = s.end_segment(f);
    for (int i = first; i < end; ++i)
      for (int j = i + 2; j < end; ++j) overlap(i, j, "a fiber overlaps itself");
    for (int g = f + 1; g < s.fibers(); ++g) {
      const auto fg = static_cast<std::size_t>(g), ff = static_cast<std::size_t>(f);
      if (!any_image_within(box, centres[fg] - centres[ff], reach)) continue;
      for (int i = first; i < end; ++i)
        for (int j = s.first_segment(g); j < s.end_segment(g); ++j)
          overlap(i, j, "fibers overlap");
    }
  }
}

}  // namespace flocsim
