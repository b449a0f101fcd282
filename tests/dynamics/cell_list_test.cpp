// Cell list == brute force over all pairs under the Lees–Edwards minimum image (DESIGN §4.8).
//
// Both sides compute each separation with the same box.minimum_image call on the same raw
// centres and keep it when its squared norm is <= cutoff^2, so the comparison is exact: same
// pairs, same order, bitwise the same separation and nz. No tolerance is needed, and any
// missed or duplicated pair is a stencil error, not rounding.
#include "dynamics/cell_list.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dynamics/brute_force_pairs.h"

namespace flocsim {
namespace {

using test::brute_force_pairs;

// Runs the cell list and checks it against brute force; returns the number of pairs.
std::size_t expect_matches_brute_force(const LeesEdwardsBox& box, const std::vector<Vec3>& centres,
                                       double cutoff, const std::string& label) {
  CellList list;
  list.build(box, centres, cutoff);
  std::vector<NeighbourPair> found;
  list.find_pairs(found);
  const std::vector<NeighbourPair> expected = brute_force_pairs(box, centres, cutoff);

  EXPECT_EQ(found.size(), expected.size()) << label;
  // Walk both sorted lists together to name the first pair that differs.
  std::size_t a = 0, b = 0;
  while (a < found.size() && b < expected.size()) {
    const NeighbourPair& f = found[a];
    const NeighbourPair& e = expected[b];
    if (f.i == e.i && f.j == e.j) {
      EXPECT_EQ(f.nz, e.nz) << label << " pair " << f.i << "," << f.j;
      EXPECT_EQ(f.separation, e.separation) << label << " pair " << f.i << "," << f.j;
      ++a;
      ++b;
    } else if (std::make_pair(f.i, f.j) < std::make_pair(e.i, e.j)) {
      ADD_FAILURE() << label << ": extra or out-of-order pair " << f.i << "," << f.j;
      ++a;
    } else {
      ADD_FAILURE() << label << ": missed pair " << e.i << "," << e.j << " at distance "
                    << e.separation.norm() << " (cutoff " << cutoff << ", nz " << e.nz << ")";
      ++b;
    }
    if (::testing::Test::HasFailure()) break;
  }
  return found.size();
}

// Straight fibers of `segments` segments of half-length l, centre of mass uniform in the box and
// orientation uniform: the segment centres of fibers near a face lie outside the box, as they do
// in the simulation (fibers are wrapped whole).
std::vector<Vec3> random_fibers(int fibers, int segments, double half_length, double side,
                                std::mt19937_64& rng) {
  std::uniform_real_distribution<double> in_box(0.0, side);
  std::normal_distribution<double> normal;
  std::vector<Vec3> centres;
  for (int f = 0; f < fibers; ++f) {
    const Vec3 com(in_box(rng), in_box(rng), in_box(rng));
    const Vec3 p = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    for (int s = 0; s < segments; ++s) {
      centres.push_back(com + (2.0 * half_length * (s - 0.5 * (segments - 1))) * p);
    }
  }
  return centres;
}

constexpr double kCutoff = 2 * 15 + 2 + 0.33;  // 2l + 2b + h_c for l = 15 [b]

TEST(CellList, MatchesBruteForceForRandomSuspensions) {
  std::mt19937_64 rng(42);
  for (const int segments_total : {300, 1000, 3000}) {
    for (const double offset_fraction : {0.0, 0.3, 0.999}) {
      // side / cutoff = 6.4: six cells per side, a non-integer LE shift in cells.
      const double side = 6.4 * kCutoff;
      const LeesEdwardsBox box{side, offset_fraction * side};
      const std::vector<Vec3> centres = random_fibers(segments_total / 5, 5, 15.0, side, rng);
      const std::string label = std::to_string(segments_total) + " segments, offset " +
                                std::to_string(offset_fraction) + " side";
      const std::size_t pairs = expect_matches_brute_force(box, centres, kCutoff, label);
      std::printf("  %-40s %7zu pairs\n", label.c_str(), pairs);
      if (HasFailure()) return;
    }
  }
}

TEST(CellList, MatchesBruteForceInSmallBoxes) {
  // side / cutoff from 1.5 to 4.5. Below four cells per side the list falls back to one cell
  // (all pairs); below 2 a pair may be within the cutoff through two images, and both sides
  // keep the minimum image. At 4.5 the sheared stencil's four columns are the whole row.
  std::mt19937_64 rng(7);
  const int expected_cells[] = {1, 1, 1, 1, 1, 4};
  const double ratios[] = {1.5, 2.0, 2.5, 3.0, 3.5, 4.5};
  for (int r = 0; r < 6; ++r) {
    for (const double offset_fraction : {0.0, 0.3, 0.999}) {
      const double side = ratios[r] * kCutoff;
      const LeesEdwardsBox box{side, offset_fraction * side};
      const std::vector<Vec3> centres = random_fibers(60, 5, 15.0, side, rng);
      const std::string label = "side/cutoff " + std::to_string(ratios[r]) + ", offset " +
                                std::to_string(offset_fraction) + " side";
      CellList list;
      list.build(box, centres, kCutoff);
      EXPECT_EQ(list.cells_per_side(), expected_cells[r]) << label;
      const std::size_t pairs = expect_matches_brute_force(box, centres, kCutoff, label);
      std::printf("  %-40s %7zu pairs\n", label.c_str(), pairs);
      if (HasFailure()) return;
    }
  }
}

TEST(CellList, MatchesBruteForceForPointsOnCellAndBoxFaces) {
  // Coordinates on every cell face (k w, including 0 and side itself), one cutoff beyond a
  // face, and just inside the top face; many pairs sit at exactly the cutoff along an axis.
  // Offsets: whole numbers of cells (the sheared stencil's extra column is then not needed
  // but must not duplicate), a non-integer shift, and just below a full side.
  const double cutoff = 7.0;
  const double side = 48.0;  // six cells of side 8: every face coordinate is exact
  const double cell = side / 6.0;
  std::vector<double> coordinates;
  for (int k = 0; k <= 6; ++k) {
    coordinates.push_back(k * cell);
    coordinates.push_back(std::min(k * cell + cutoff, side));
  }
  coordinates.push_back(std::nextafter(side, 0.0));
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, coordinates.size() - 1);
  std::vector<Vec3> centres;
  for (int k = 0; k < 600; ++k) {
    centres.emplace_back(coordinates[pick(rng)], coordinates[pick(rng)], coordinates[pick(rng)]);
  }
  for (const double offset : {0.0, cell, 2.0 * cell, 0.3 * side, std::nextafter(side, 0.0)}) {
    const LeesEdwardsBox box{side, offset};
    char label[64];
    std::snprintf(label, sizeof label, "faces, offset %.17g", offset);
    const std::size_t pairs = expect_matches_brute_force(box, centres, cutoff, label);
    std::printf("  %-40s %7zu pairs\n", label, pairs);
    if (HasFailure()) return;
  }
}

TEST(CellList, PairsAreUniqueSortedAndCarryTheirImage) {
  // Each pair once with i < j, ascending (i, j), and separation = r_j - r_i - nz (offset, 0,
  // side) - (mx side, my side, 0) with integer mx, my: checked to 1e-9 b, the rounding of
  // coordinates of a few hundred b.
  std::mt19937_64 rng(11);
  const double side = 5.3 * kCutoff;
  const LeesEdwardsBox box = LeesEdwardsBox::at_strain(side, 12.7);
  const std::vector<Vec3> centres = random_fibers(200, 5, 15.0, side, rng);
  CellList list;
  list.build(box, centres, kCutoff);
  std::vector<NeighbourPair> pairs;
  list.find_pairs(pairs);
  ASSERT_FALSE(pairs.empty());
  int crossing_z = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const NeighbourPair& p = pairs[k];
    ASSERT_LT(p.i, p.j);
    if (k > 0) {
      ASSERT_LT(std::make_pair(pairs[k - 1].i, pairs[k - 1].j), std::make_pair(p.i, p.j));
    }
    const Vec3 lattice =
        centres[p.j] - centres[p.i] - p.separation - p.nz * Vec3(box.offset, 0.0, side);
    ASSERT_NEAR(lattice.z(), 0.0, 1e-9);
    ASSERT_NEAR(lattice.x() / side, std::round(lattice.x() / side), 1e-9);
    ASSERT_NEAR(lattice.y() / side, std::round(lattice.y() / side), 1e-9);
    ASSERT_LE(p.separation.norm(), kCutoff * (1 + 1e-15));
    if (p.nz != 0) ++crossing_z;
  }
  EXPECT_GT(crossing_z, 0) << "the sample should exercise the sheared faces";
}

TEST(CellList, ReusedAcrossBuildsAndEmptyInputs) {
  // One list, rebuilt for different boxes, strains and sizes (buffers shrink and grow).
  std::mt19937_64 rng(5);
  CellList list;
  std::vector<NeighbourPair> pairs;
  list.build(LeesEdwardsBox{100.0, 0.0}, std::vector<Vec3>{}, kCutoff);
  list.find_pairs(pairs);
  EXPECT_TRUE(pairs.empty());
  list.build(LeesEdwardsBox{100.0, 0.0}, std::vector<Vec3>{Vec3(1, 2, 3)}, kCutoff);
  list.find_pairs(pairs);
  EXPECT_TRUE(pairs.empty());
  for (const double strain : {0.0, 0.25, 3.9}) {
    for (const int fibers : {400, 20, 150}) {
      const double side = 7.1 * kCutoff;
      const LeesEdwardsBox box = LeesEdwardsBox::at_strain(side, strain);
      const std::vector<Vec3> centres = random_fibers(fibers, 5, 15.0, side, rng);
      list.build(box, centres, kCutoff);
      list.find_pairs(pairs);
      EXPECT_EQ(pairs.size(), brute_force_pairs(box, centres, kCutoff).size());
      EXPECT_EQ(pairs.size(), expect_matches_brute_force(box, centres, kCutoff, "reuse"));
    }
  }
}

TEST(CellList, CellsAreNoSmallerThanTheCutoff) {
  std::mt19937_64 rng(1);
  const double side = 6.4 * kCutoff;
  CellList list;
  list.build(LeesEdwardsBox{side, 0.0}, random_fibers(200, 5, 15.0, side, rng), kCutoff);
  EXPECT_EQ(list.cells_per_side(), 6);
  EXPECT_GE(list.cell_side(), kCutoff);
  // Few segments: the cell count is capped near one per segment: floor(cbrt(100)) + 1 = 5.
  list.build(LeesEdwardsBox{side, 0.0}, random_fibers(20, 5, 15.0, side, rng), kCutoff);
  EXPECT_EQ(list.cells_per_side(), 5);
  EXPECT_THROW(list.build(LeesEdwardsBox{side, 0.0}, std::vector<Vec3>{}, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace flocsim
