// Floc percolation on hand-built states: a ring of straight fibers that closes through the
// periodic boundary spans the box along that axis, the same ring in a larger box does not, and
// a ring across the sheared z boundary is found through the Lees–Edwards offset. The answers
// are exact (integer lattice images).
#include "metrics/percolation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "model/fiber_geometry.h"

namespace flocsim {
namespace {

Params straight_fibers(double box_in_L) {
  ModelSpec spec;
  spec.theta_eq = 0.0;
  spec.phi_eq = 0.0;
  spec.fibers = 4;
  spec.box = box_in_L;
  return make_params(spec);
}

// Four straight fibers along the unit vector u, centres 0.6 L apart so that neighbours
// overlap by 0.4 L, side by side along n (normal to u) with a surface gap of 0.1 b (inside the
// contact range 0.33 b). A fifth would sit at 2.4 L u from the first: where that is a lattice
// vector of the box, fiber 3 touches fiber 0's image and the ring closes.
State ring(const Params& P, const Vec3& u, const Vec3& n) {
  const Quat to_axis = Quat::FromTwoVectors(Vec3::UnitZ(), u);
  State s;
  s.segments_per_fiber = P.N_seg;
  for (int k = 0; k < 4; ++k) {
    const Vec3 c = Vec3::Constant(0.5 * P.box_side) + (0.6 * k - 0.9) * P.L * u + (k % 2) * 2.1 * n;
    append_equilibrium_fiber(P, c, to_axis, s);
  }
  return s;
}

TEST(Percolation, RingThroughTheBoundarySpansTheBox) {
  const Params P = straight_fibers(2.4);
  const State s = ring(P, Vec3::UnitX(), Vec3::UnitZ());
  const FlocPercolation p = floc_percolation(P, s, LeesEdwardsBox{P.box_side, 0.0, 1.0});
  ASSERT_EQ(p.sizes.size(), 1u);
  EXPECT_EQ(p.sizes[0], 4);
  EXPECT_TRUE(p.spans[0][0]);
  EXPECT_FALSE(p.spans[0][1]);
  EXPECT_FALSE(p.spans[0][2]);
  EXPECT_TRUE(p.largest_spans());
}

TEST(Percolation, OpenChainInALargerBoxDoesNotSpan) {
  const Params P = straight_fibers(3.0);  // fiber 3 ends 0.2 L short of fiber 0's image
  const State s = ring(P, Vec3::UnitX(), Vec3::UnitZ());
  const FlocPercolation p = floc_percolation(P, s, LeesEdwardsBox{P.box_side, 0.0, 1.0});
  ASSERT_EQ(p.sizes.size(), 1u);
  EXPECT_EQ(p.sizes[0], 4);
  EXPECT_FALSE(p.largest_spans());
}

TEST(Percolation, RingAcrossTheShearedBoundaryIsFoundThroughTheOffset) {
  // Fibers tilted by alpha from z in the x-z plane: 2.4 L u = (delta, 0, side) with side =
  // 2.4 L cos(alpha), delta = 2.4 L sin(alpha), the lattice vector of the z+ image when the
  // Lees–Edwards offset is delta.
  const double alpha = 0.3;
  const Params P = straight_fibers(2.4 * std::cos(alpha));
  const Vec3 u(std::sin(alpha), 0.0, std::cos(alpha)), n(std::cos(alpha), 0.0, -std::sin(alpha));
  const State s = ring(P, u, n);
  const double delta = 2.4 * P.L * std::sin(alpha);
  const FlocPercolation sheared = floc_percolation(P, s, LeesEdwardsBox{P.box_side, delta, 1.0});
  ASSERT_EQ(sheared.sizes.size(), 1u);
  EXPECT_EQ(sheared.sizes[0], 4);
  EXPECT_TRUE(sheared.spans[0][2]);
  EXPECT_FALSE(sheared.spans[0][1]);
  // Without the offset the image of fiber 0 lies delta = 0.71 L away in x: an open chain.
  const FlocPercolation plain = floc_percolation(P, s, LeesEdwardsBox{P.box_side, 0.0, 1.0});
  ASSERT_EQ(plain.sizes.size(), 1u);
  EXPECT_FALSE(plain.largest_spans());
}

}  // namespace
}  // namespace flocsim
