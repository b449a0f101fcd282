// Closest points between segments against a dense brute force, and the spherocylinder contact
// geometry built on them (DESIGN §4.5).
#include "dynamics/segment_distance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "dynamics/box.h"

namespace flocsim {
namespace {

// Squared distance from point x to segment [b0, b1]: the projection onto the segment is exact,
// so this is the true minimum over t for one fixed point.
double point_segment_distance2(const Vec3& x, const Vec3& b0, const Vec3& b1) {
  const Vec3 db = b1 - b0;
  const double c = db.squaredNorm();
  const double t = c > 0.0 ? std::clamp((x - b0).dot(db) / c, 0.0, 1.0) : 0.0;
  return (b0 + t * db - x).squaredNorm();
}

// min over s of F(s) = min_t |A(s) - B(t)|^2, with F evaluated exactly by projection. F is
// convex (a partial minimum of a jointly convex function), so the minimiser lies within one
// grid step of the best grid point; a ternary search there pins it down.
double brute_force_distance2(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  const auto F = [&](double s) { return point_segment_distance2(a0 + s * (a1 - a0), b0, b1); };
  constexpr int grid = 256;
  int best = 0;
  double best_value = F(0.0);
  for (int k = 1; k <= grid; ++k) {
    const double value = F(static_cast<double>(k) / grid);
    if (value < best_value) {
      best_value = value;
      best = k;
    }
  }
  double lo = std::max(0, best - 1) / static_cast<double>(grid);
  double hi = std::min(grid, best + 1) / static_cast<double>(grid);
  for (int iteration = 0; iteration < 100; ++iteration) {  // (2/3)^100 ~ 1e-18 of the bracket
    const double m1 = lo + (hi - lo) / 3.0;
    const double m2 = hi - (hi - lo) / 3.0;
    if (F(m1) < F(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return std::min(best_value, F(0.5 * (lo + hi)));
}

struct SegmentPair {
  Vec3 a0, a1, b0, b1;
};

class PairGenerator {
 public:
  explicit PairGenerator(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  Vec3 point(double extent) {
    return Vec3(uniform(-extent, extent), uniform(-extent, extent), uniform(-extent, extent));
  }
  Vec3 direction() {
    std::normal_distribution<double> normal;
    return Vec3(normal(rng_), normal(rng_), normal(rng_)).normalized();
  }
  // Unit vector at `angle` [rad] from unit p, turned about a random perpendicular.
  Vec3 tilted(const Vec3& p, double angle) {
    const Vec3 perpendicular = p.cross(direction()).normalized();
    return (std::cos(angle) * p + std::sin(angle) * perpendicular).normalized();
  }
  // Segment on the line through `origin` along p, from parameter u0 to u1 [b].
  static SegmentPair on_lines(const Vec3& oa, const Vec3& pa, double ua0, double ua1,
                              const Vec3& ob, const Vec3& pb, double ub0, double ub1) {
    return {oa + ua0 * pa, oa + ua1 * pa, ob + ub0 * pb, ob + ub1 * pb};
  }

  SegmentPair generic() { return {point(10), point(10), point(10), point(10)}; }

  SegmentPair exactly_parallel() {
    // Integer directions and offsets: b1 - b0 is an exact multiple of a1 - a0.
    std::uniform_int_distribution<int> small(-4, 4);
    Vec3 d(small(rng_), small(rng_), small(rng_));
    if (d.isZero()) d = Vec3(1, 2, 3);
    const Vec3 a0(small(rng_), small(rng_), small(rng_));
    const Vec3 b0(small(rng_), small(rng_), small(rng_));
    const double ka = std::uniform_int_distribution<int>(1, 3)(rng_);
    const double kb = std::uniform_int_distribution<int>(-3, 3)(rng_);
    return {a0, a0 + ka * d, b0, b0 + (kb == 0.0 ? 2.0 : kb) * d};
  }

  SegmentPair nearly_parallel() {
    const Vec3 p = direction();
    const double angle = std::pow(10.0, uniform(-9.0, -4.0));
    const Vec3 q = tilted(p, angle);
    const Vec3 ob = point(3.0);
    return on_lines(Vec3::Zero(), p, uniform(-15, 0), uniform(0, 15), ob, q, uniform(-15, 0),
                    uniform(0, 15));
  }

  SegmentPair collinear(bool overlapping) {
    const Vec3 p = direction();
    const Vec3 o = point(5.0);
    const double a_lo = uniform(-10, 0), a_hi = uniform(0, 10);
    const double b_lo = overlapping ? uniform(a_lo, a_hi) : a_hi + uniform(0.01, 5);
    const double b_hi = b_lo + uniform(0.5, 10);
    // Either orientation of b.
    return uniform(0, 1) < 0.5 ? on_lines(o, p, a_lo, a_hi, o, p, b_lo, b_hi)
                               : on_lines(o, p, a_lo, a_hi, o, p, b_hi, b_lo);
  }

  SegmentPair crossing() {
    const Vec3 x = point(5.0);
    return on_lines(x, direction(), uniform(-10, 0), uniform(0, 10), x, direction(),
                    uniform(-10, 0), uniform(0, 10));
  }

  SegmentPair end_to_end() {
    const Vec3 joint = point(5.0);
    SegmentPair pair{joint + uniform(1, 10) * direction(), joint, joint,
                     joint + uniform(1, 10) * direction()};
    if (uniform(0, 1) < 0.5) std::swap(pair.b0, pair.b1);
    return pair;
  }

  SegmentPair zero_length() {
    SegmentPair pair = generic();
    const double which = uniform(0, 3);
    if (which < 1) {
      pair.a1 = pair.a0;
    } else if (which < 2) {
      pair.b1 = pair.b0;
    } else {
      pair.a1 = pair.a0;
      pair.b1 = pair.b0;
    }
    return pair;
  }

  // Segments of half-length 8 around centres in a sheared box of side 60; b is taken at the
  // image of its centre nearest a's centre, as the contact code does.
  SegmentPair periodic(const LeesEdwardsBox& box) {
    const Vec3 ca(uniform(0, box.side), uniform(0, box.side), uniform(0, box.side));
    const Vec3 cb(uniform(0, box.side), uniform(0, box.side), uniform(0, box.side));
    const Vec3 cb_image = ca + box.minimum_image(cb - ca);
    const Vec3 pa = 8.0 * direction(), pb = 8.0 * direction();
    return {ca - pa, ca + pa, cb_image - pb, cb_image + pb};
  }

 private:
  std::mt19937_64 rng_;
};

// Distances are compared, not squared distances: both routines evaluate |P - Q| from points
// whose coordinates are at most ~60 b, so each carries an absolute rounding error of a few
// ulp(60) ~ 1e-14 b. Where the segments cross, d is linear in the parameter error, and the
// brute force's ternary search stops once F's differences drown in rounding, ~1e-13 b from the
// minimum (the largest deviation seen, 1.7e-13 b, is of that kind). 1e-11 b is two orders above
// these and ten orders below the contact range h_c = 0.33 b.
constexpr double kDistanceTolerance = 1e-11;  // [b]

void check_category(const std::string& name, int count, const std::function<SegmentPair()>& make) {
  double worst_excess = 0.0;     // max(robust - brute): the robust answer must not be worse
  double worst_deviation = 0.0;  // max |robust - brute|
  for (int k = 0; k < count; ++k) {
    const SegmentPair p = make();
    const SegmentClosest c = closest_points(p.a0, p.a1, p.b0, p.b1);
    ASSERT_GE(c.s, 0.0);
    ASSERT_LE(c.s, 1.0);
    ASSERT_GE(c.t, 0.0);
    ASSERT_LE(c.t, 1.0);
    // The reported points are the parameters' points, and distance2 is theirs.
    ASSERT_EQ(c.point_a, Vec3(p.a0 + c.s * (p.a1 - p.a0)));
    ASSERT_EQ(c.point_b, Vec3(p.b0 + c.t * (p.b1 - p.b0)));
    ASSERT_EQ(c.distance2, (c.point_b - c.point_a).squaredNorm());

    const double robust = std::sqrt(c.distance2);
    const double brute = std::sqrt(brute_force_distance2(p.a0, p.a1, p.b0, p.b1));
    worst_excess = std::max(worst_excess, robust - brute);
    worst_deviation = std::max(worst_deviation, std::abs(robust - brute));
    ASSERT_LE(robust, brute + kDistanceTolerance)
        << name << " pair " << k << ": a = " << p.a0.transpose() << " -> " << p.a1.transpose()
        << ", b = " << p.b0.transpose() << " -> " << p.b1.transpose();
    ASSERT_NEAR(robust, brute, kDistanceTolerance) << name << " pair " << k;
  }
  std::printf("  %-18s %6d pairs  max(robust - brute) = %9.2e b  max |robust - brute| = %9.2e b\n",
              name.c_str(), count, worst_excess, worst_deviation);
}

TEST(SegmentDistance, AgreesWithBruteForceOnHundredThousandPairs) {
  PairGenerator gen(20240611);
  const LeesEdwardsBox box{60.0, 0.37 * 60.0};
  const std::array<std::pair<std::string, std::function<SegmentPair()>>, 10> categories{{
      {"generic", [&] { return gen.generic(); }},
      {"exactly parallel", [&] { return gen.exactly_parallel(); }},
      {"nearly parallel", [&] { return gen.nearly_parallel(); }},
      {"collinear overlap", [&] { return gen.collinear(true); }},
      {"collinear disjoint", [&] { return gen.collinear(false); }},
      {"crossing", [&] { return gen.crossing(); }},
      {"end to end", [&] { return gen.end_to_end(); }},
      {"zero length", [&] { return gen.zero_length(); }},
      {"periodic images", [&] { return gen.periodic(box); }},
      {"generic (again)", [&] { return gen.generic(); }},
  }};
  for (const auto& [name, make] : categories) {
    check_category(name, 10000, make);
    if (HasFatalFailure()) return;
  }
}

// Cases with answers by hand. Exact comparisons where every quantity is exactly representable.
TEST(SegmentDistance, PerpendicularSkewSegments) {
  const SegmentClosest c = closest_points({-1, 0, 0}, {1, 0, 0}, {0, -1, 3}, {0, 1, 3});
  EXPECT_EQ(c.s, 0.5);
  EXPECT_EQ(c.t, 0.5);
  EXPECT_EQ(c.distance2, 9.0);
}

TEST(SegmentDistance, ParallelOverlappingPicksPointsOnTheOverlap) {
  const SegmentClosest c = closest_points({0, 0, 0}, {4, 0, 0}, {1, 0, 2}, {6, 0, 2});
  EXPECT_EQ(c.distance2, 4.0);
  EXPECT_GE(c.point_a.x(), 1.0);
  EXPECT_LE(c.point_a.x(), 4.0);
  EXPECT_EQ(c.point_a.x(), c.point_b.x());
}

TEST(SegmentDistance, CollinearDisjointJoinsTheNearEnds) {
  const SegmentClosest c = closest_points({0, 0, 0}, {1, 0, 0}, {5, 0, 0}, {3, 0, 0});
  EXPECT_EQ(c.s, 1.0);
  EXPECT_EQ(c.t, 1.0);
  EXPECT_EQ(c.distance2, 4.0);
}

TEST(SegmentDistance, NearlyParallelOffsetSegmentsJoinTheNearEnds) {
  // The infinite lines are almost parallel (angle 1e-9), so their closest points are ~1e9 b
  // away; a formula that solves for them and then clamps lands on the wrong ends. Exact
  // answer: a1 = (1,0,0) to b0 = (2,0,1), squared distance 2 (within rounding of 1e-9 terms).
  const SegmentClosest c = closest_points({0, 0, 0}, {1, 0, 0}, {2, 0, 1}, {3, 1e-9, 1});
  EXPECT_EQ(c.s, 1.0);
  EXPECT_EQ(c.t, 0.0);
  EXPECT_NEAR(c.distance2, 2.0, 1e-15);
}

TEST(SegmentDistance, SharedEndpointAndDegenerateSegments) {
  EXPECT_EQ(closest_points({0, 0, 0}, {1, 2, 3}, {1, 2, 3}, {4, -1, 0}).distance2, 0.0);
  // Point to segment: (0, 3, 0) projects onto the middle of the x axis segment.
  const SegmentClosest point_segment = closest_points({0, 3, 0}, {0, 3, 0}, {-2, 0, 0}, {2, 0, 0});
  EXPECT_EQ(point_segment.t, 0.5);
  EXPECT_EQ(point_segment.distance2, 9.0);
  // Point to point.
  EXPECT_EQ(closest_points({1, 1, 1}, {1, 1, 1}, {1, 1, 3}, {1, 1, 3}).distance2, 4.0);
}

TEST(SegmentDistance, SymmetricUnderSwappingSegments) {
  // Same distance whichever segment comes first, to rounding (1e-12 b for coordinates ~10 b).
  PairGenerator gen(7);
  for (int k = 0; k < 1000; ++k) {
    const SegmentPair p = k % 2 ? gen.generic() : gen.nearly_parallel();
    const double ab = std::sqrt(closest_points(p.a0, p.a1, p.b0, p.b1).distance2);
    const double ba = std::sqrt(closest_points(p.b0, p.b1, p.a0, p.a1).distance2);
    ASSERT_NEAR(ab, ba, 1e-12) << k;
  }
}

TEST(SpherocylinderContact, GapNormalAndContactPointOfSkewPair) {
  // a along x through the origin, b along y at height 2.5: axes 2.5 apart at (0,0,0)/(0,0,2.5).
  const SpherocylinderContact c =
      spherocylinder_contact({0, 0, 0}, {1, 0, 0}, 5.0, {0, 0, 2.5}, {0, 1, 0}, 5.0);
  EXPECT_DOUBLE_EQ(c.distance, 2.5);
  EXPECT_DOUBLE_EQ(c.gap, 0.5);
  EXPECT_EQ(c.normal, Vec3(0, 0, 1));
  EXPECT_EQ(c.contact_point, Vec3(0, 0, 1.25));
  EXPECT_EQ(c.axial_a, 0.0);
  EXPECT_EQ(c.axial_b, 0.0);
}

TEST(SpherocylinderContact, AxialCoordinatesAndMidpointAtAnEnd) {
  // b sits beyond a's +x end: closest points a's tip (4,0,0) and b's centre (7,0,0) shifted.
  const SpherocylinderContact c =
      spherocylinder_contact({0, 0, 0}, {1, 0, 0}, 4.0, {7, 1, 0}, {0, 0, 1}, 3.0);
  EXPECT_DOUBLE_EQ(c.axial_a, 4.0);
  EXPECT_DOUBLE_EQ(c.axial_b, 0.0);
  EXPECT_TRUE(c.closest_a.isApprox(Vec3(4, 0, 0), 1e-15));
  EXPECT_TRUE(c.closest_b.isApprox(Vec3(7, 1, 0), 1e-15));
  EXPECT_NEAR(c.gap, std::sqrt(10.0) - 2.0, 1e-15);
  EXPECT_TRUE(c.normal.isApprox(Vec3(3, 1, 0) / std::sqrt(10.0), 1e-15));
  // Midway between the surface points closest_a + n and closest_b - n.
  const Vec3 surface_a = c.closest_a + c.normal, surface_b = c.closest_b - c.normal;
  EXPECT_TRUE(c.contact_point.isApprox(0.5 * (surface_a + surface_b), 1e-15));
}

TEST(SpherocylinderContact, IntersectingAxesGiveANormalPerpendicularToBoth) {
  // Axes cross at (1, 2, 3); the normal must be p_a x p_b up to sign, pointing towards b's
  // centre, and flip when a and b swap.
  const Vec3 x(1, 2, 3);
  const Vec3 pa = Vec3(1, 1, 0).normalized(), pb = Vec3(0, 1, 1).normalized();
  const Vec3 ca = x + 2.0 * pa, cb = x - 3.0 * pb + Vec3::Zero();
  const SpherocylinderContact ab = spherocylinder_contact(ca, pa, 5.0, cb, pb, 5.0);
  const SpherocylinderContact ba = spherocylinder_contact(cb, pb, 5.0, ca, pa, 5.0);
  EXPECT_LT(ab.distance, kCoincidentAxisDistance);
  EXPECT_NEAR(ab.gap, -2.0, 1e-14);
  EXPECT_NEAR(ab.normal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(ab.normal.dot(pa), 0.0, 1e-15);
  EXPECT_NEAR(ab.normal.dot(pb), 0.0, 1e-15);
  EXPECT_GE(ab.normal.dot(cb - ca), 0.0);
  EXPECT_TRUE(ba.normal.isApprox(-ab.normal, 1e-15));
  EXPECT_TRUE(ab.contact_point.isApprox(x, 1e-14));
}

TEST(SpherocylinderContact, CoincidentParallelAxesGiveAFixedPerpendicular) {
  // Same line, overlapping: no direction from the points or the centres; the normal must still
  // be a unit vector perpendicular to the axis, and the same on every call.
  const Vec3 p = Vec3(1, 2, 2) / 3.0;
  const SpherocylinderContact c1 =
      spherocylinder_contact({5, 5, 5}, p, 4.0, Vec3(5, 5, 5) + p, p, 4.0);
  const SpherocylinderContact c2 =
      spherocylinder_contact({5, 5, 5}, p, 4.0, Vec3(5, 5, 5) + p, p, 4.0);
  EXPECT_NEAR(c1.normal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(c1.normal.dot(p), 0.0, 1e-15);
  EXPECT_EQ(c1.normal, c2.normal);
  EXPECT_NEAR(c1.gap, -2.0, 1e-14);
  // Parallel axes side by side, 1e-10 b apart (below kCoincidentAxisDistance, far above
  // rounding at the origin): the normal is across them, from the centre separation.
  const Vec3 across = p.cross(Vec3::UnitX()).normalized();
  const SpherocylinderContact c3 =
      spherocylinder_contact(Vec3::Zero(), p, 4.0, 1e-10 * across, p, 4.0);
  EXPECT_TRUE(c3.normal.isApprox(across, 1e-9));
}

TEST(SpherocylinderContact, AntisymmetricNormalAndSharedContactPoint) {
  // Swapping a and b: same gap and contact point, opposite normal, to rounding (1e-12).
  PairGenerator gen(99);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 ca = gen.point(5.0), cb = gen.point(5.0);
    const Vec3 pa = gen.direction(), pb = gen.direction();
    const double la = gen.uniform(0.0, 8.0), lb = gen.uniform(0.0, 8.0);
    const SpherocylinderContact ab = spherocylinder_contact(ca, pa, la, cb, pb, lb);
    const SpherocylinderContact ba = spherocylinder_contact(cb, pb, lb, ca, pa, la);
    ASSERT_NEAR(ab.gap, ba.gap, 1e-12) << k;
    ASSERT_TRUE(ab.contact_point.isApprox(ba.contact_point, 1e-12)) << k;
    ASSERT_TRUE(ab.normal.isApprox(-ba.normal, 1e-9)) << k;
    ASSERT_NEAR(ab.normal.norm(), 1.0, 1e-15) << k;
  }
}

}  // namespace
}  // namespace flocsim
