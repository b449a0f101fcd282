// Contacts through more than one periodic image: a segment longer than about half the box (a
// one-segment fiber of length L in a box of 1.5 L, the paper's smallest) meets another at two
// images at once, each a contact of its own (NeighborSearch::find, LeesEdwardsBox::for_each_image).
#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/neighbor_search.h"
#include "dynamics/segment_distance.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"

namespace flocsim {
namespace {

// The rigid fibers of the short-fiber study (Figs. 10–12): N_seg 1, r_p 35 (segment length
// 70 b), in a box of 1.5 L = 105 b, so the search's cutoff 2l + 2b + h_c = 72.3 b exceeds half
// the box.
ModelSpec short_rigid_spec() {
  ModelSpec spec;
  spec.segments = 1;
  spec.aspect_ratio = 35.0;
  spec.box = 1.5;
  spec.concentration = 52.4;
  spec.theta_eq = 0.0;
  spec.phi_eq = 0.0;
  spec.mu_stat = 20.0;
  spec.dt = 1e-3;
  return spec;
}

// (a, b, nz, h) of a contact; h rounded to 1e-9 b so that the two computations compare.
using Key = std::tuple<int, int, int, long long>;
Key key(int a, int b, int nz, double h) { return {a, b, nz, std::llround(h * 1e9)}; }

// Every contact of every segment pair at every image, by plain enumeration of the lattice
// vectors k (delta, 0, side) + (m side, p side, 0) with |k|, |p| <= 2, |m| <= 3: independent of
// the minimum image and of for_each_image.
std::vector<Key> every_image_contact(const Params& P, const State& s, const LeesEdwardsBox& box) {
  std::vector<Key> out;
  for (int a = 0; a < s.segments(); ++a) {
    for (int b = a + 1; b < s.segments(); ++b) {
      if (s.fiber_of(a) == s.fiber_of(b) && b - a < 2) continue;
      for (int k = -2; k <= 2; ++k)
        for (int p = -2; p <= 2; ++p)
          for (int m = -3; m <= 3; ++m) {
            const Vec3 image = s.r[b] - Vec3(k * box.offset + m * box.side, p * box.side, k * box.side);
            const auto g = spherocylinder_contact(s.r[a], axis(s.q[a]), P.l, image, axis(s.q[b]), P.l);
            if (g.gap < P.h_c) out.push_back(key(a, b, k, g.gap));
          }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Two parallel rods along x, 70 b long in a 105 b box, centres 50 b apart in x and 2.1 b apart
// in y: b's image at +50 b and the one at -55 b both lie beside a (their x ranges overlap a's),
// each at a gap of 0.1 b. The minimum image alone finds one of the two.
TEST(ContactImages, ParallelRodsInASmallBoxTouchAtTwoImages) {
  ModelSpec spec = short_rigid_spec();
  spec.concentration = 0.0;
  spec.fibers = 2;
  const Params P = make_params(spec);
  ASSERT_DOUBLE_EQ(P.box_side, 105.0);
  State s;
  s.segments_per_fiber = 1;
  const Quat along_x = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX());
  append_equilibrium_fiber(P, Vec3(30.0, 50.0, 50.0), along_x, s);
  append_equilibrium_fiber(P, Vec3(80.0, 52.1, 50.0), along_x, s);
  std::vector<Contact> contacts;
  NeighborSearch(P, 1).find(s, LeesEdwardsBox::at_strain(P.box_side, 0.0), contacts);
  ASSERT_EQ(contacts.size(), 2u);
  for (const Contact& c : contacts) {
    EXPECT_EQ(c.seg_a, 0);
    EXPECT_EQ(c.seg_b, 1);
    EXPECT_EQ(c.nz, 0);
    EXPECT_NEAR(c.h, 0.1, 1e-12);  // parallel axes 2.1 b apart
    EXPECT_NEAR(c.n.y(), 1.0, 1e-12);
  }
  // b's centre next to a: +50 b and -55 b in x (G_a - G_b = r_b(image) - r_a).
  std::vector<double> dx;
  for (const Contact& c : contacts) dx.push_back((c.G_a - c.G_b).x());
  std::sort(dx.begin(), dx.end());
  EXPECT_NEAR(dx[0], -55.0, 1e-9);
  EXPECT_NEAR(dx[1], 50.0, 1e-9);
}

// A sheared suspension of the short rigid fibers: the search finds exactly the contacts of the
// plain enumeration of all images, at several Lees–Edwards offsets, among them contacts at an
// image other than the minimum image of the two centres, which a minimum-image search misses
// (else the test would not test what it is for).
TEST(ContactImages, SearchEqualsEveryImageOfEveryPairInAShearedSmallBox) {
  const Params P = make_params(short_rigid_spec());
  Simulation sim(P, random_suspension(P, 2));
  int other_image = 0, checked = 0;
  for (int step = 0; step <= 300; ++step) {
    if (step % 60 == 0) {
      sim.evaluate();
      const State& s = sim.state();
      std::vector<Key> found;
      for (const Contact& c : sim.contacts()) {
        found.push_back(key(c.seg_a, c.seg_b, c.nz, c.h));
        const Vec3 minimum = sim.box().minimum_image(s.r[c.seg_b] - s.r[c.seg_a]);
        if ((c.G_a - c.G_b - minimum).norm() > 1.0) ++other_image;
      }
      std::sort(found.begin(), found.end());
      ASSERT_EQ(found, every_image_contact(P, s, sim.box())) << "step " << step;
      ++checked;
    }
    sim.step();
  }
  EXPECT_EQ(checked, 6);
  EXPECT_GT(other_image, 0) << "every contact at the minimum image: the case is not exercised";
}

// Placement avoids overlaps at every image, not only at the minimum one.
TEST(ContactImages, PlacementLeavesNoOverlapAtAnyImage) {
  const Params P = make_params(short_rigid_spec());
  const State s = random_suspension(P, 5);
  for (const Key& k : every_image_contact(P, s, LeesEdwardsBox::at_strain(P.box_side, 0.0)))
    EXPECT_GT(std::get<3>(k), 0) << "segments " << std::get<0>(k) << ", " << std::get<1>(k);
}

// A configuration whose fibers overlap only through their second image is refused.
TEST(ContactImages, ConfigurationOverlappingAtTheSecondImageIsRefused) {
  ModelSpec spec = short_rigid_spec();
  spec.concentration = 0.0;
  spec.fibers = 2;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = 1;
  const Quat along_x = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX());
  append_equilibrium_fiber(P, Vec3(30.0, 50.0, 50.0), along_x, s);
  // b falls by 0.04 b per b along x: beside a, its minimum image (+50 b in x) is at least
  // 2.8 b from a's axis, its image at -55 b down to 0.8 b (overlap 1.2 b, beyond the 0.5 b that
  // configuration files may have).
  const Quat tilted = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3(1.0, -0.04, 0.0).normalized());
  append_equilibrium_fiber(P, Vec3(80.0, 52.2, 50.0), tilted, s);
  const auto g_min = spherocylinder_contact(s.r[0], axis(s.q[0]), P.l, s.r[1], axis(s.q[1]), P.l);
  const auto g_other = spherocylinder_contact(s.r[0], axis(s.q[0]), P.l,
                                              s.r[1] - Vec3(P.box_side, 0.0, 0.0), axis(s.q[1]), P.l);
  ASSERT_GT(g_min.gap, 0.0);
  ASSERT_LT(g_other.gap, -kConfigurationOverlap);
  EXPECT_THROW(check_configuration(P, s), ConfigurationError);
}

// A box no longer than a segment's reach would need a segment's contact with its own image.
TEST(ContactImages, BoxShorterThanASegmentsReachIsRefused) {
  ModelSpec spec = short_rigid_spec();
  spec.box = 1.0;  // side L = 70 b, reach 72.3 b
  try {
    make_params(spec);
    FAIL() << "no error";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("suspension.box"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("72.3"), std::string::npos) << e.what();
  }
  spec.box = 1.04;  // 72.8 b
  EXPECT_NO_THROW(make_params(spec));
}

}  // namespace
}  // namespace flocsim
