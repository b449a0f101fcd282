#include "metrics/structure_factor.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace flocsim {
namespace {

TEST(StructureFactor, SameForEveryImageOfTheCentresUnderLeesEdwards) {
  // k of the sheared lattice dotted with an image vector is a multiple of 2 pi, so moving any
  // centre by a1, a2 or a3 = (delta, 0, s) leaves S unchanged (to round-off of phases ~1e3).
  const LeesEdwardsBox box{300.0, 71.5, 1.0};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, box.side);
  std::vector<Vec3> centres, images;
  for (int j = 0; j < 50; ++j) {
    centres.emplace_back(u(rng), u(rng), u(rng));
    const int n1 = j % 3 - 1, n2 = j % 5 - 2, n3 = j % 7 - 3;
    images.push_back(centres.back() + Vec3(n1 * box.side + n3 * box.offset, n2 * box.side,
                                           n3 * box.side));
  }
  for (const auto& n : {std::array{1, 0, 0}, std::array{0, 1, 0}, std::array{0, 0, 1},
                        std::array{2, -1, 3}}) {
    const Vec3 k = lattice_wave_vector(box, n[0], n[1], n[2]);
    EXPECT_NEAR(structure_factor(images, k), structure_factor(centres, k), 1e-10);
  }
  // A vector off the sheared lattice, k(1, 0, 0) of the unsheared box, is not invariant.
  const Vec3 unsheared(2.0 * std::numbers::pi / box.side, 0.0, 0.0);
  EXPECT_GT(std::abs(structure_factor(images, unsheared) - structure_factor(centres, unsheared)),
            1e-3);
}

TEST(StructureFactor, PointLatticeGivesZeroOneClumpGivesN) {
  // m^3 centres on a cubic lattice of spacing s/m: every lowest mode sums m roots of unity to 0.
  // (At delta = 0 the flow mode is k(1, 0, 0).) All centres at one point: |sum|^2 / N = N.
  const LeesEdwardsBox box{120.0, 0.0, 1.0};
  std::vector<Vec3> lattice, clump;
  const int m = 4;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        lattice.push_back(box.side / m * Vec3(i + 0.3, j + 0.1, k + 0.7));
        clump.emplace_back(10.0, 20.0, 30.0);
      }
  const LowestModes on_lattice = lowest_modes(lattice, box);
  const LowestModes clumped = lowest_modes(clump, box);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(on_lattice.S[a], 0.0, 1e-12);
    EXPECT_NEAR(clumped.S[a], m * m * m, 1e-9);
    EXPECT_DOUBLE_EQ(on_lattice.k_side[a], 1.0);
  }
}

TEST(StructureFactor, SlabAcrossTheGradientShowsOnlyInTheGradientMode) {
  // Centres spread uniformly in x and y but all at one height z: the gradient mode sees one
  // plane (S = N), the flow and vorticity modes a random gas (S ~ 1, exponentially distributed).
  const LeesEdwardsBox box{200.0, 40.0, 1.0};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, box.side);
  const int n = 400;
  std::vector<Vec3> slab;
  for (int j = 0; j < n; ++j) slab.emplace_back(u(rng), u(rng), 50.0);
  const LowestModes modes = lowest_modes(slab, box);
  EXPECT_NEAR(modes.S[2], n, 1e-9);
  // The flow mode's z part (2 pi / s)(0 - 0.2) shifts every phase by the same amount here.
  EXPECT_LT(modes.S[0], 10.0);  // P(S > 10) = e^-10 for a gas
  EXPECT_LT(modes.S[1], 10.0);
  EXPECT_NEAR(modes.k_side[0], std::hypot(1.0, 0.2), 1e-12);
}

TEST(StructureFactor, IdealGasAveragesOne) {
  // For N independent uniform centres <S(k)> = 1 at any k != 0 of the lattice; S of one sample
  // is exponential with mean 1, so the mean of 3 x 300 samples has standard error 0.033:
  // the tolerance 0.15 is 4.5 of them.
  const LeesEdwardsBox box{150.0, 33.0, 1.0};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, box.side);
  double sum = 0.0;
  const int samples = 300;
  for (int t = 0; t < samples; ++t) {
    std::vector<Vec3> gas;
    for (int j = 0; j < 200; ++j) gas.emplace_back(u(rng), u(rng), u(rng));
    const LowestModes modes = lowest_modes(gas, box);
    sum += modes.S[0] + modes.S[1] + modes.S[2];
  }
  EXPECT_NEAR(sum / (3.0 * samples), 1.0, 0.15);
}

TEST(StructureFactor, NoCentresIsRefused) {
  EXPECT_THROW(structure_factor({}, Vec3(1.0, 0.0, 0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim
