// The star test floc of the paper's Fig. 5 (Sec. 3.2, after Farnood et al. 1994): five
// inherently straight fibers interwoven into a star, alone in shear, in the plane of shear.
//
// Construction (deterministic; lengths in b):
// - The star lies in the flow–gradient (x–z) plane, centred at the box centre c. Fiber k
//   (k = 0..4) runs along the line {x : (x - c) . n_k = d}, n_k = (cos a_k, 0, sin a_k),
//   a_k = pi/2 + 2 pi k/5, direction t_k = (-sin a_k, 0, cos a_k), its middle at the foot
//   c + d n_k; d = star_offset L. The five lines are the sides of a pentagram: every pair of
//   them crosses once, fiber k meeting k +- 1 at s = +-d tan 36 deg (the inner pentagon) and
//   k +- 2 at s = +-d tan 72 deg (the star's tips), s measured along t_k from its middle.
// - Over and under: along each fiber, ordered by s, the crossings alternate; fiber k passes
//   over the fiber it meets first and under the next, and so on. That this assignment is
//   consistent (k over j at their crossing iff j under k) holds for the pentagram (checked when
//   the star is built; the only other consistent one is its mirror image).
// - Out of the plane: fiber k stays in the vertical plane through its line (the vorticity
//   direction y is "up") and bends only at its joints, about the body axis e2 = t_k x y, with no
//   twist (frames e1 = y, e2, p rotated by the segment's slope beta about e2). Its joint heights
//   Y_0..Y_Nseg (the ends and joints) minimise the discrete bending sum_m (Y_(m-1) - 2 Y_m +
//   Y_(m+1))^2 subject to the height at each crossing being +-(1 + h/2), over or under (the
//   plane's two fibers then have axes 2 + h apart: surface gap h = star_gap). The joints' s
//   positions follow from the slopes (each segment projects to 2 l cos beta); the two are
//   iterated to a fixed point. Then the actual gap of each crossing pair (closest points of the
//   tilted segments, spherocylinder_contact) is measured and the crossing heights corrected
//   until every crossing's gap is star_gap to 1e-9 b.
// - So every crossing starts as a contact (0 <= h < h_c) and no fibers overlap; the fibers,
//   straight at rest, are elastically bent where they pass over and under each other and press
//   on each other at the crossings, and friction holds the star.
//
// "Intact" (for the mu_crit study): the five fibers form one contact cluster at the last frame
// (`flocsim analyze --json`: "single_floc" true, "flocs" [5]): the star holds only through its
// contacts, so a star that lost one fiber has lost its weave. How far the fibers came apart is
// "largest_center_distance_last" against "_first" (metrics/floc_cohesion.h; 0.19 L as built).
#pragma once

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

inline constexpr int kStarFibers = 5;

struct StarSpec {
  double offset = 0.1;  // d / L: distance of each fiber's axis from the star's centre
  double gap = 0.15;    // surface gap h at every crossing [b]
};

// The star in the box of `P` (P.N_fib must be 5). Throws ConfigurationError (naming
// initial.star_offset, initial.star_gap, fiber.segments or suspension.box with what is allowed)
// when the star cannot be woven with these parameters or does not fit the box without meeting
// its periodic images.
State star_floc(const Params& P, const StarSpec& spec);

// Radius of the star [b]: the largest distance of a fiber surface point from its centre. The
// box side must exceed 2 star_radius + h_c, so that the star, however it turns in the plane,
// does not meet its images.
double star_radius(const Params& P, const State& star);

}  // namespace flocsim
