// The star test floc of Fig. 5 (dynamics/star_floc.h): five fibers of 7 segments, woven over and
// under, every crossing a contact, no overlap, deterministic; and the cohesion metric that says
// whether it is intact (metrics/floc_cohesion.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/neighbor_search.h"
#include "dynamics/segment_distance.h"
#include "dynamics/star_floc.h"
#include "metrics/contact_graph.h"
#include "metrics/floc_cohesion.h"
#include "model/fiber_geometry.h"

namespace flocsim {
namespace {

// The paper's star: (N_seg, r_p, theta_eq, phi_eq) = (7, 56, 0, 0), alone in a 3 L box.
Params star_params(double box = 3.0) {
  ModelSpec spec;
  spec.segments = 7;
  spec.aspect_ratio = 56.0;
  spec.theta_eq = 0.0;
  spec.phi_eq = 0.0;
  spec.fibers = kStarFibers;
  spec.box = box;
  spec.mu_stat = 10.0;
  return make_params(spec);
}

// Closest approach of fibers a and b over all their segment pairs (no box: the star lies well
// inside it).
SpherocylinderContact closest(const Params& P, const State& s, int a, int b) {
  SpherocylinderContact best;
  best.gap = INFINITY;
  for (int i = s.first_segment(a); i < s.first_segment(a) + P.N_seg; ++i)
    for (int j = s.first_segment(b); j < s.first_segment(b) + P.N_seg; ++j) {
      const auto c = spherocylinder_contact(s.r[i], axis(s.q[i]), P.l, s.r[j], axis(s.q[j]), P.l);
      if (c.gap < best.gap) best = c;
    }
  return best;
}

TEST(StarFloc, FiveFibersOfSevenSegmentsClosedAndWithoutOverlap) {
  const Params P = star_params();
  const State s = star_floc(P, StarSpec{});
  EXPECT_EQ(s.fibers(), 5);
  EXPECT_EQ(s.segments_per_fiber, 7);
  ASSERT_EQ(s.segments(), 35);
  // Joints closed to round-off of coordinates ~170 b (1e-16 relative).
  EXPECT_LT(max_joint_gap(P, s), 1e-11);
  // Every gap >= 0: all segment pairs of different fibers, and non-adjacent ones of one fiber.
  double least = INFINITY;
  for (int i = 0; i < s.segments(); ++i)
    for (int j = i + 1; j < s.segments(); ++j) {
      if (s.fiber_of(i) == s.fiber_of(j) && j == i + 1) continue;
      least = std::min(least, spherocylinder_contact(s.r[i], axis(s.q[i]), P.l, s.r[j],
                                                     axis(s.q[j]), P.l)
                                  .gap);
    }
  EXPECT_GE(least, 0.0);
  EXPECT_NO_THROW(check_configuration(P, s));
  // Inherently straight fibers bent at their joints only about the body e2 axis: no twist, no
  // bend about e1 (the deviation from the straight rest shape is psi = (0, psi_2, 0)).
  for (int f = 0; f < s.fibers(); ++f)
    for (int i = s.first_segment(f); i + 1 < s.first_segment(f) + P.N_seg; ++i) {
      const Vec3 psi = joint_deviation(s.q[i], s.q[i + 1], Quat::Identity());
      EXPECT_LT(std::abs(psi.x()) + std::abs(psi.z()), 1e-12) << "joint " << i;
    }
  // In the flow-gradient plane (y the vorticity axis): the centres within a few b of y = side/2.
  for (const Vec3& r : s.r) EXPECT_LT(std::abs(r.y() - 0.5 * P.box_side), 4.0);
}

TEST(StarFloc, EveryPairCrossesInContactAndTheCrossingsAlternateOverAndUnder) {
  const Params P = star_params();
  const StarSpec spec{0.1, 0.15};
  const State s = star_floc(P, spec);
  // Each of the 10 pairs meets at a gap of star_gap (the generator corrects it to 1e-9 b).
  for (int a = 0; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) EXPECT_NEAR(closest(P, s, a, b).gap, spec.gap, 1e-8);

  // The engine's own contact detection: every fiber touches the four others, one cluster.
  NeighborSearch search(P);
  std::vector<Contact> contacts;
  const LeesEdwardsBox box = LeesEdwardsBox::at_strain(P.box_side, 0.0);
  search.find(s, box, contacts);
  std::vector<SegmentPair> pairs;
  for (const Contact& c : contacts) pairs.push_back({c.seg_a, c.seg_b});
  const std::vector<FiberPair> touching = fibers_in_contact(pairs, P.N_seg);
  EXPECT_EQ(touching.size(), 10u);
  std::vector<int> partners(5, 0);
  for (const FiberPair& fp : touching) {
    ++partners[static_cast<std::size_t>(fp.a)];
    ++partners[static_cast<std::size_t>(fp.b)];
  }
  for (int f = 0; f < 5; ++f) EXPECT_EQ(partners[static_cast<std::size_t>(f)], 4) << "fiber " << f;
  const Cohesion c = cohesion(s, box, pairs);
  EXPECT_EQ(c.largest_cluster, 5);
  EXPECT_TRUE(c.intact());

  // Over/under from the geometry: at each crossing the fiber whose closest point is higher in y
  // passes over. Along every fiber, ordered by position along its end-to-end direction, the
  // crossings alternate, so every fiber is both over and under others.
  for (int f = 0; f < 5; ++f) {
    const Vec3 start = s.r[s.first_segment(f)];
    const Vec3 along = (s.r[s.first_segment(f) + P.N_seg - 1] - start).normalized();
    std::vector<std::pair<double, int>> crossings;  // position along f, +1 over / -1 under
    for (int g = 0; g < 5; ++g) {
      if (g == f) continue;
      const SpherocylinderContact k = closest(P, s, f, g);
      crossings.emplace_back((k.closest_a - start).dot(along),
                             k.closest_a.y() > k.closest_b.y() ? 1 : -1);
    }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t k = 1; k < crossings.size(); ++k)
      EXPECT_EQ(crossings[k].second, -crossings[k - 1].second)
          << "fiber " << f << ", crossings " << k - 1 << " and " << k;
  }
}

TEST(StarFloc, TheSameStarEveryTime) {
  const Params P = star_params();
  const State a = star_floc(P, StarSpec{});
  const State b = star_floc(P, StarSpec{});
  ASSERT_EQ(a.segments(), b.segments());
  EXPECT_EQ(std::memcmp(a.r.data(), b.r.data(), a.r.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.q.data(), b.q.data(), a.q.size() * sizeof(Quat)), 0);
  // Another gap is another star.
  const State c = star_floc(P, StarSpec{0.1, 0.05});
  EXPECT_NE(std::memcmp(a.r.data(), c.r.data(), a.r.size() * sizeof(Vec3)), 0);
  EXPECT_NEAR(closest(P, c, 0, 2).gap, 0.05, 1e-8);
}

TEST(StarFloc, RefusesABoxThatMeetsItsImagesAndCrossingsOffTheFibers) {
  const Params P = star_params();
  const State s = star_floc(P, StarSpec{});
  // The star spans a little more than one fiber length: 2 x radius + h_c must fit the box.
  const double radius = star_radius(P, s);
  EXPECT_GT(radius, 0.5 * P.L);
  EXPECT_LT(radius, 0.5 * P.L + 8.0);
  const auto message = [](const Params& Q, const StarSpec& spec) {
    try {
      star_floc(Q, spec);
    } catch (const ConfigurationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(star_params(1.0), StarSpec{}).find("suspension.box"), std::string::npos);
  EXPECT_NE(message(P, StarSpec{0.3, 0.15}).find("initial.star_offset = 0.3"), std::string::npos);
  EXPECT_NE(message(P, StarSpec{0.001, 0.15}).find("initial.star_offset"), std::string::npos);
}

TEST(FlocCohesion, LargestCenterDistanceThroughTheMinimumImage) {
  // Three rigid fibers (one segment each) with centres at known points in a box of side 100.
  State s;
  s.segments_per_fiber = 1;
  s.r = {Vec3(5, 50, 50), Vec3(95, 50, 50), Vec3(50, 50, 20)};
  s.q.assign(3, Quat::Identity());
  const LeesEdwardsBox box{100.0, 0.0, 1.0};
  // 5 and 95 are 10 apart through the x face; (5, 20) and (50, 50) are sqrt(45^2 + 30^2) apart.
  EXPECT_NEAR(largest_center_distance(s, box), std::hypot(45.0, 30.0), 1e-12);
  // Across the z face a Lees–Edwards offset shifts the image: (50, 50, 95) and (50, 50, 5) are
  // 10 apart in a plain box, and with offset 30 the nearest image of the second is at
  // (80, 50, 105), sqrt(30^2 + 10^2) away.
  State pair;
  pair.segments_per_fiber = 1;
  pair.r = {Vec3(50, 50, 95), Vec3(50, 50, 5)};
  pair.q.assign(2, Quat::Identity());
  EXPECT_NEAR(largest_center_distance(pair, box), 10.0, 1e-12);
  EXPECT_NEAR(largest_center_distance(pair, LeesEdwardsBox{100.0, 30.0, 1.0}), std::hypot(30.0, 10.0),
              1e-12);
  // A lone fiber, and no contacts: cluster of one, not intact among three.
  const Cohesion c = cohesion(s, box, {});
  EXPECT_EQ(c.largest_cluster, 1);
  EXPECT_FALSE(c.intact());
}

}  // namespace
}  // namespace flocsim
