// The candidate list with a skin == a search from scratch, every step (DESIGN §4.8).
//
// SkinPairList filters its listed pairs with the same box.minimum_image call on the same centres
// as a fresh search, so the comparison is exact: same pairs, same order, bitwise the same
// separation and nz. Any difference is a pair the skin bound let slip, not rounding.
#include "dynamics/pair_list.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dynamics/brute_force_pairs.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/neighbor_search.h"
#include "dynamics/segment_distance.h"
#include "dynamics/simulation.h"
#include "model/params.h"

namespace flocsim {
namespace {

using test::brute_force_pairs;

// Returns "" when equal, else the first difference.
std::string first_difference(const std::vector<NeighbourPair>& found,
                             const std::vector<NeighbourPair>& expected) {
  if (found.size() != expected.size())
    return "pair count " + std::to_string(found.size()) + " != " + std::to_string(expected.size());
  for (std::size_t k = 0; k < found.size(); ++k) {
    const NeighbourPair &f = found[k], &e = expected[k];
    if (f.i != e.i || f.j != e.j || f.nz != e.nz || f.separation != e.separation)
      return "pair " + std::to_string(k) + ": (" + std::to_string(f.i) + "," +
             std::to_string(f.j) + ") against (" + std::to_string(e.i) + "," +
             std::to_string(e.j) + ")";
  }
  return "";
}

// Points carried by the shear (u = gammadot z e_x) plus a random walk, wrapped back into the box
// whenever they leave it, as wrap_fibers does with fibers; the offset passes through several
// whole box lengths. `jump_every` > 0 teleports one point across the box now and then.
void shear_random_walk(double skin, double noise, int jump_every, long* rebuilds) {
  const double side = 50.0, cutoff = 7.0, dgamma = 3e-3;
  const int count = 300, steps = 1000;  // strain 3
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, side);
  std::normal_distribution<double> normal(0.0, noise);
  std::vector<Vec3> centres(count);
  for (Vec3& r : centres) r = Vec3(uniform(rng), uniform(rng), uniform(rng));

  SkinPairList list(cutoff, skin);
  std::vector<NeighbourPair> found;
  for (int step = 0; step <= steps; ++step) {
    const LeesEdwardsBox box = LeesEdwardsBox::at_strain(side, step * dgamma);
    list.find_pairs(box, centres, found);
    const std::string difference = first_difference(found, brute_force_pairs(box, centres, cutoff));
    ASSERT_EQ(difference, "") << "step " << step << ", skin " << skin;
    // Move to the next step: affine shear, the walk, the wrap into the box.
    const LeesEdwardsBox next = LeesEdwardsBox::at_strain(side, (step + 1) * dgamma);
    for (Vec3& r : centres) {
      r += Vec3(dgamma * r.z() + normal(rng), normal(rng), normal(rng));
      r += next.wrap_shift(r);
    }
    if (jump_every > 0 && step % jump_every == jump_every - 1)
      centres[static_cast<std::size_t>(step) % count] += Vec3(0.37 * side, 0.0, 0.21 * side);
  }
  *rebuilds = list.rebuilds();
  std::printf("skin %g, walk %g per step, jumps every %d steps: %ld rebuilds in %d steps\n", skin,
              noise, jump_every, *rebuilds, steps + 1);
}

TEST(SkinPairList, SameAsAFreshSearchEveryStepUnderShearWrapsAndJumps) {
  long rebuilds = 0, with_jumps = 0;
  shear_random_walk(1.5, 0.02, 0, &rebuilds);
  // The affine drift alone ends a list within skin / (dgamma R) = 1.5 / (3e-3 * 8.5) = 59 steps,
  // so at least 1001 / 59 = 17 rebuilds; the walk (0.02 per step) shortens the lists a little
  // (seen 37). Fewer than one rebuild in ten steps shows that the skin is used.
  EXPECT_GE(rebuilds, 17) << "a list outlived what the bound allows";
  EXPECT_LT(rebuilds, 100) << "the skin saved few rebuilds";
  shear_random_walk(1.5, 0.02, 97, &with_jumps);  // each jump forces a rebuild (seen 42)
  EXPECT_GT(with_jumps, rebuilds);
}

TEST(SkinPairList, NoSkinRebuildsEveryCall) {
  long rebuilds = 0;
  shear_random_walk(0.0, 0.05, 0, &rebuilds);
  EXPECT_EQ(rebuilds, 1001);
}

TEST(SkinPairList, RejectsBadArguments) {
  EXPECT_THROW(SkinPairList(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SkinPairList(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(SkinPairList(1.0, std::nan("")), std::invalid_argument);
}

// The contact search of a run (the list kept from step to step, the cheap rejections before
// the exact gap) against every pair of segments tested with the exact gap alone.
TEST(NeighborSearch, ContactsOfASheared160FiberRunEqualTheExactTestOfEveryPair) {
  ModelSpec spec;
  spec.segments = 5;
  spec.aspect_ratio = 75.0;
  spec.concentration = 20.0;
  spec.box = 2.0;
  spec.theta_eq = 0.8;
  spec.phi_eq = 0.7;
  spec.mu_stat = 20.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 3));
  int checked = 0;
  for (int step = 0; step < 200; ++step) {
    sim.evaluate();
    if (step % 20 == 0) {
      const State& s = sim.state();
      const LeesEdwardsBox box = sim.box();
      std::vector<std::pair<int, int>> expected;
      for (int a = 0; a < s.segments(); ++a) {
        for (int b = a + 1; b < s.segments(); ++b) {
          if (s.fiber_of(a) == s.fiber_of(b) && b - a < 2) continue;
          const Vec3 d = box.minimum_image(s.r[b] - s.r[a]);
          const auto geom =
              spherocylinder_contact(s.r[a], axis(s.q[a]), P.l, s.r[a] + d, axis(s.q[b]), P.l);
          if (geom.gap < P.h_c) expected.emplace_back(a, b);
        }
      }
      std::vector<std::pair<int, int>> found;
      for (const Contact& c : sim.contacts()) found.emplace_back(c.seg_a, c.seg_b);
      ASSERT_EQ(found, expected) << "step " << step;
      checked += static_cast<int>(expected.size());
    }
    sim.step();
  }
  EXPECT_GT(checked, 50) << "too few contacts to test the search";
  EXPECT_LT(sim.candidate_list_rebuilds(), 200 / 3) << "the list was rebuilt nearly every step";
}

}  // namespace
}  // namespace flocsim
