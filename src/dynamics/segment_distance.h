// Closest points between two line segments, and the contact geometry of two spherocylinders
// built on them (DESIGN §4.5).
//
// The segment routine follows Eberly's robust algorithm: the squared distance
//   R(s, t) = |A(s) - B(t)|^2,  A(s) = a0 + s (a1 - a0),  B(t) = b0 + t (b1 - b0),
// is a convex quadratic on the square [0,1]^2. Its minimum lies on the part of the line
// dR/ds = 0 inside the square (or on an edge s = 0 or s = 1 when that line misses the square);
// along that piece dR/dt is monotone, so one sign test per end locates the minimum. No step
// divides by the determinant a c - b^2, which is what makes the naive formula fail for parallel
// and nearly parallel segments; zero-length segments reduce to point-segment projection.
#pragma once

#include "model/state.h"

namespace flocsim {

struct SegmentClosest {
  double s = 0.0;  // parameter on segment a, in [0, 1]: point_a = a0 + s (a1 - a0)
  double t = 0.0;  // parameter on segment b, in [0, 1]: point_b = b0 + t (b1 - b0)
  Vec3 point_a = Vec3::Zero();
  Vec3 point_b = Vec3::Zero();
  double distance2 = 0.0;  // |point_b - point_a|^2 [b^2]
};

// Closest points of segments [a0, a1] and [b0, b1]. When the minimiser is not unique (parallel
// overlapping segments) one of the minimising pairs is returned, always the same for the same
// input. Accuracy is set by the coordinates: pass them relative to a nearby origin.
SegmentClosest closest_points(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1);

// Contact geometry of two spherocylinders of equal radius whose axes run from centre - l p to
// centre + l p. `centre_b` must be the image of b nearest to a (apply the box's minimum image
// to centre_b - centre_a first); every output point is in a's frame.
struct SpherocylinderContact {
  double gap = 0.0;             // h = distance between axes - 2 radius [b]; negative on overlap
  double distance = 0.0;        // distance between the two axis segments [b]
  Vec3 normal = Vec3::UnitX();  // unit vector from a's closest axis point towards b's
  Vec3 contact_point = Vec3::Zero();  // midway between the two closest surface points [b]
  Vec3 closest_a = Vec3::Zero();      // closest point on a's axis [b]
  Vec3 closest_b = Vec3::Zero();      // closest point on b's axis [b]
  double axial_a = 0.0;  // closest_a = centre_a + axial_a p_a, axial_a in [-l_a, l_a] [b]
  double axial_b = 0.0;  // closest_b = centre_b + axial_b p_b, axial_b in [-l_b, l_b] [b]
};

// Below this axis distance [b] the direction closest_b - closest_a is rounding noise (or zero
// when the axes intersect); the normal is then chosen from the axes themselves: along
// p_a x p_b, or, for parallel axes, perpendicular to p_a. Its sign makes n . (centre_b -
// centre_a) >= 0, so swapping a and b flips it.
inline constexpr double kCoincidentAxisDistance = 1e-9;

// p_a, p_b unit axes; half_length_a, half_length_b >= 0 [b]; radius [b] (1 in model units).
SpherocylinderContact spherocylinder_contact(const Vec3& centre_a, const Vec3& p_a,
                                             double half_length_a, const Vec3& centre_b,
                                             const Vec3& p_b, double half_length_b,
                                             double radius = 1.0);

}  // namespace flocsim
