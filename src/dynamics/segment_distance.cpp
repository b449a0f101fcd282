#include "dynamics/segment_distance.h"

#include <algorithm>
#include <cmath>

namespace flocsim {
namespace {

// R(s, t) = a s^2 - 2 b s t + c t^2 + 2 d s - 2 e t + |a0 - b0|^2 with the coefficients below;
// half-derivatives: dR/ds / 2 = a s - b t + d, dR/dt / 2 = -b s + c t - e.
struct Quadratic {
  double a, b, c, d, e;
  double ds(double s, double t) const { return a * s - b * t + d; }
  double dt(double s, double t) const { return -b * s + c * t - e; }
};

// Minimiser on [0, 1] of a convex quadratic whose half-derivative rises linearly from h0 at
// z = 0 to h1 at z = 1 (slope = h1 - h0 > 0).
double clamped_root(double slope, double h0, double h1) {
  if (h0 >= 0.0) return 0.0;
  if (h1 <= 0.0) return 1.0;
  return std::min(-h0 / slope, 1.0);  // h0 < 0 < h1 puts the root in (0, 1) up to rounding
}

// Where the line dR/ds = 0 crosses a line t = const, relative to the square: -1 left of it
// (s <= 0), +1 right of it (s >= 1), 0 inside. Decided from the exact signs of the derivative
// at the two corners, so the branches below never divide by a quantity of the wrong sign.
int classify(double h0, double h1) {
  if (h0 >= 0.0) return -1;
  if (h1 <= 0.0) return +1;
  return 0;
}

struct Endpoint {
  double s, t;
  enum class Edge { s0, s1, t0, t1 } edge;
};

double clamp01(double x) {
  return std::clamp(x, 0.0, 1.0);
}

}  // namespace

SegmentClosest closest_points(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  const Vec3 da = a1 - a0;
  const Vec3 db = b1 - b0;
  const Vec3 w = a0 - b0;
  const Quadratic q{da.dot(da), da.dot(db), db.dot(db), da.dot(w), db.dot(w)};

  // dR/ds / 2 and dR/dt / 2 at the corners (s, t) = (0,0), (1,0), (0,1), (1,1). Chained so that
  // b = 0 gives f01 == f00 and f11 == f10 exactly.
  const double f00 = q.d, f10 = f00 + q.a, f01 = f00 - q.b, f11 = f10 - q.b;
  const double g00 = -q.e, g10 = g00 - q.b, g01 = g00 + q.c, g11 = g10 + q.c;

  double s = 0.0, t = 0.0;
  if (q.a > 0.0 && q.c > 0.0) {
    const int class_t0 = classify(f00, f10);  // crossing of dR/ds = 0 with the edge t = 0
    const int class_t1 = classify(f01, f11);  // ... and with the edge t = 1
    if (class_t0 == -1 && class_t1 == -1) {
      s = 0.0;
      t = clamped_root(q.c, g00, g01);
    } else if (class_t0 == +1 && class_t1 == +1) {
      s = 1.0;
      t = clamped_root(q.c, g10, g11);
    } else {
      // The line dR/ds = 0 cuts the square in a chord from `lo` to `hi`, t rising from lo to
      // hi. Mixed classes imply b != 0 with the sign that keeps f/b in [0, 1].
      using Edge = Endpoint::Edge;
      const auto on_t0 = [&] { return Endpoint{clamped_root(q.a, f00, f10), 0.0, Edge::t0}; };
      const auto on_t1 = [&] { return Endpoint{clamped_root(q.a, f01, f11), 1.0, Edge::t1}; };
      const auto on_s0 = [&] { return Endpoint{0.0, clamp01(f00 / q.b), Edge::s0}; };
      const auto on_s1 = [&] { return Endpoint{1.0, clamp01(f10 / q.b), Edge::s1}; };
      const Endpoint lo = class_t0 == 0 ? on_t0() : class_t0 < 0 ? on_s0() : on_s1();
      const Endpoint hi = class_t1 == 0 ? on_t1() : class_t1 < 0 ? on_s0() : on_s1();

      // Along the chord dR/ds = 0, so R changes only through t and its slope is dR/dt, which
      // is monotone (R convex). If R rises from `lo` (falls into `hi`), the minimum is at that
      // end -- or, when the end sits on an edge s = const, further along that edge, where
      // dR/ds > 0 (< 0) keeps s pinned and the edge minimiser in t is exact.
      const auto settle = [&](const Endpoint& end) {
        if (end.edge == Edge::s0) {
          s = 0.0;
          t = clamped_root(q.c, g00, g01);
        } else if (end.edge == Edge::s1) {
          s = 1.0;
          t = clamped_root(q.c, g10, g11);
        } else {
          s = end.s;
          t = end.t;
        }
      };
      const double slope_lo = q.dt(lo.s, lo.t);
      const double slope_hi = q.dt(hi.s, hi.t);
      if (slope_lo >= 0.0) {
        settle(lo);
      } else if (slope_hi <= 0.0) {
        settle(hi);
      } else {
        const double z = clamp01(slope_lo / (slope_lo - slope_hi));
        s = clamp01(lo.s + z * (hi.s - lo.s));
        t = clamp01(lo.t + z * (hi.t - lo.t));
      }
    }
  } else if (q.a > 0.0) {  // b is a point: project it on a
    s = clamped_root(q.a, f00, f10);
  } else if (q.c > 0.0) {  // a is a point: project it on b
    t = clamped_root(q.c, g00, g01);
  }

  SegmentClosest out;
  out.s = s;
  out.t = t;
  out.point_a = a0 + s * da;
  out.point_b = b0 + t * db;
  out.distance2 = (out.point_b - out.point_a).squaredNorm();
  return out;
}

namespace {

// Unit vector perpendicular to unit p, the same for the same p: p x e_k with e_k the basis
// vector least aligned with p.
Vec3 fixed_perpendicular(const Vec3& p) {
  const Vec3 m = p.cwiseAbs();
  const Vec3 e = (m.x() <= m.y() && m.x() <= m.z()) ? Vec3::UnitX()
                 : (m.y() <= m.z())                 ? Vec3::UnitY()
                                                    : Vec3::UnitZ();
  return p.cross(e).normalized();
}

// Normal for axes that touch or intersect: perpendicular to both axes when they cross, else
// perpendicular to p_a towards b's centre; oriented so that n . (centre_b - centre_a) >= 0.
Vec3 normal_from_axes(const Vec3& p_a, const Vec3& p_b, const Vec3& centre_separation) {
  // Below this sine of the angle between the axes the cross product's direction is dominated
  // by rounding; treat the axes as parallel.
  constexpr double parallel_sine = 1e-6;
  Vec3 n = p_a.cross(p_b);
  const double sine = n.norm();
  if (sine > parallel_sine) {
    n /= sine;
  } else {
    // The part of the centre separation across p_a carries a rounding error of ~1e-16 of the
    // separation; well above that it gives a direction, below it the axes are one line.
    const Vec3 across = centre_separation - centre_separation.dot(p_a) * p_a;
    const double across_norm = across.norm();
    const double noise = 1e-12 * (1.0 + centre_separation.norm());
    n = across_norm > noise ? Vec3(across / across_norm) : fixed_perpendicular(p_a);
  }
  return n.dot(centre_separation) < 0.0 ? Vec3(-n) : n;
}

}  // namespace

SpherocylinderContact spherocylinder_contact(const Vec3& centre_a, const Vec3& p_a,
                                             double half_length_a, const Vec3& centre_b,
                                             const Vec3& p_b, double half_length_b, double radius) {
  // Work relative to a's centre: the closest-point arithmetic then sees coordinates of the
  // size of the segments, not of the box.
  const Vec3 separation = centre_b - centre_a;
  const Vec3 half_a = half_length_a * p_a;
  const Vec3 half_b = half_length_b * p_b;
  const SegmentClosest c =
      closest_points(-half_a, half_a, separation - half_b, separation + half_b);

  SpherocylinderContact out;
  out.distance = std::sqrt(c.distance2);
  out.gap = out.distance - 2.0 * radius;
  out.normal = out.distance > kCoincidentAxisDistance ? Vec3((c.point_b - c.point_a) / out.distance)
                                                      : normal_from_axes(p_a, p_b, separation);
  out.closest_a = centre_a + c.point_a;
  out.closest_b = centre_a + c.point_b;
  // The surface points closest_a + radius n and closest_b - radius n have this midpoint.
  out.contact_point = centre_a + 0.5 * (c.point_a + c.point_b);
  out.axial_a = (2.0 * c.s - 1.0) * half_length_a;
  out.axial_b = (2.0 * c.t - 1.0) * half_length_b;
  return out;
}

}  // namespace flocsim
