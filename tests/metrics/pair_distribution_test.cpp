// g(r) of point sets with a known answer: the ideal gas, a simple cubic lattice, planted clusters,
// and a pair that is close only through the Lees–Edwards image.
#include "metrics/pair_distribution.h"

#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace flocsim {
namespace {

constexpr double kL = 150.0;          // fiber length [b] (r_p = 75)
constexpr double kSide = 1.5 * kL;    // zeta = 1.5, the paper's smallest box

std::vector<Vec3> uniform_centers(std::mt19937_64& rng, int n, double side) {
  std::uniform_real_distribution<double> u(0.0, side);
  std::vector<Vec3> c(static_cast<std::size_t>(n));
  for (Vec3& x : c) x = Vec3(u(rng), u(rng), u(rng));
  return c;
}

double shell_volume(double r_in, double r_out) {
  return 4.0 / 3.0 * std::numbers::pi * (std::pow(r_out, 3) - std::pow(r_in, 3));
}

TEST(PairDistribution, BinsRunFromZeroToHalfTheSideInStepsOfTwoHundredthsOfL) {
  const PairDistribution g = PairDistributionAccumulator(kSide, kL).result();
  // side/2 = 0.75 L holds 37 whole bins of 0.02 L; the half bin left over is dropped.
  ASSERT_EQ(g.r_over_L.size(), 37u);
  EXPECT_DOUBLE_EQ(g.bin_width, 0.02 * kL);
  EXPECT_DOUBLE_EQ(g.r_over_L.front(), 0.01);
  EXPECT_DOUBLE_EQ(g.r_over_L.back(), 0.73);
  // side/2 an exact multiple of the bin width keeps its last bin.
  EXPECT_EQ(PairDistributionAccumulator(2.0 * kL, kL).bins(), 50);
}

TEST(PairDistribution, RejectsBadBinsAndMismatchedFrames) {
  EXPECT_THROW(PairDistributionAccumulator(kSide, kL, 0.0), std::invalid_argument);
  EXPECT_THROW(PairDistributionAccumulator(kSide, -1.0), std::invalid_argument);
  EXPECT_THROW(PairDistributionAccumulator(kSide, kL, 0.8), std::invalid_argument);
  PairDistributionAccumulator acc(kSide, kL);
  const std::vector<Vec3> two = {Vec3(1, 1, 1), Vec3(2, 2, 2)};
  EXPECT_THROW(acc.add_frame(two, LeesEdwardsBox{2.0 * kSide, 0.0}), std::invalid_argument);
  EXPECT_THROW(acc.add_frame(std::span(two).first(1), LeesEdwardsBox{kSide, 0.0}),
               std::invalid_argument);
  EXPECT_THROW(g_first_bin(PairDistribution{}), std::invalid_argument);
}

// Uniform random centres: every minimum-image separation is uniform over the cube (a
// fundamental cell of the sheared image lattice), so g = 1 exactly in expectation, whatever
// the offset.
class IdealGas : public ::testing::TestWithParam<double> {};

TEST_P(IdealGas, GIsOneWithinItsStandardError) {
  const LeesEdwardsBox box{kSide, GetParam() * kSide};
  std::mt19937_64 rng(20040101);
  PairDistributionAccumulator acc(kSide, kL);
  constexpr int kFibers = 200, kFrames = 2000;
  for (int f = 0; f < kFrames; ++f) acc.add_frame(uniform_centers(rng, kFibers, kSide), box);
  const PairDistribution g = acc.result();
  ASSERT_EQ(g.frames, kFrames);

  double mean = 0.0, chi2 = 0.0, var_mean = 0.0;
  for (std::size_t k = 0; k < g.g.size(); ++k) {
    ASSERT_GT(g.g_error[k], 0.0) << "bin " << k;
    // 4 sigma per bin: for 37 Gaussian bins a 0.2% chance of one false alarm per offset.
    EXPECT_LT(std::abs(g.g[k] - 1.0), 4.0 * g.g_error[k])
        << "bin " << k << " r/L = " << g.r_over_L[k] << " g = " << g.g[k] << " +- "
        << g.g_error[k];
    mean += g.g[k];
    chi2 += std::pow((g.g[k] - 1.0) / g.g_error[k], 2);
    var_mean += g.g_error[k] * g.g_error[k];
  }
  const auto bins = static_cast<double>(g.g.size());
  mean /= bins;
  // The mean over bins has standard error ~0.0015 here (~400 pair counts in the first bin over
  // the 2000 frames, growing as r^2 outwards), so 1% is about 6 sigma.
  EXPECT_NEAR(mean, 1.0, 0.01) << "standard error " << std::sqrt(var_mean) / bins;
  // The errors are honest: chi^2 per bin of 37 bins has sd 0.23; accept [0.4, 1.8].
  EXPECT_GT(chi2 / bins, 0.4);
  EXPECT_LT(chi2 / bins, 1.8);
  EXPECT_FALSE(is_flocculated(g));
}

INSTANTIATE_TEST_SUITE_P(LeesEdwardsOffsets, IdealGas, ::testing::Values(0.0, 0.3, 0.999));

// Simple cubic lattice of spacing a = 21 b, 7 cells per side; bins of 0.02 L = 1.96 b. The
// neighbour shells a, a sqrt(2), a sqrt(3), 2a fall in bins 10, 15, 18, 21 (r/Delta r = 10.71,
// 15.15, 18.56, 21.43: none near an edge).
struct Lattice {
  static constexpr double a = 21.0;
  static constexpr int cells = 7;
  static constexpr double side = a * cells;
  static constexpr double L = side / 1.5;

  static std::vector<Vec3> centers() {
    std::vector<Vec3> c;
    for (int i = 0; i < cells; ++i)
      for (int j = 0; j < cells; ++j)
        for (int k = 0; k < cells; ++k) c.emplace_back(a * i, a * j, a * k);
    return c;
  }

  static PairDistribution g(double offset) {
    PairDistributionAccumulator acc(side, L);
    acc.add_frame(centers(), LeesEdwardsBox{side, offset});
    return acc.result();
  }
};

TEST(PairDistribution, SimpleCubicLatticePeaksAtItsNeighbourShells) {
  const PairDistribution g = Lattice::g(0.0);
  const double N = Lattice::cells * Lattice::cells * Lattice::cells;
  const double V = std::pow(Lattice::side, 3);
  const double dr = g.bin_width;
  // Exact height: n neighbours per centre at that shell give N n / 2 pairs, so
  // g_k = (N n/2) / (N (N-1)/2 V_k / V) = n V / ((N-1) V_k).
  const auto height = [&](int k, int neighbours) {
    return neighbours * V / ((N - 1.0) * shell_volume(k * dr, (k + 1) * dr));
  };
  const std::set<int> peaks = {10, 15, 18, 21};
  EXPECT_NEAR(g.g[10], height(10, 6), 1e-12 * height(10, 6));    // a: 6 neighbours
  EXPECT_NEAR(g.g[15], height(15, 12), 1e-12 * height(15, 12));  // a sqrt(2): 12
  EXPECT_NEAR(g.g[18], height(18, 8), 1e-12 * height(18, 8));    // a sqrt(3): 8
  EXPECT_NEAR(g.g[21], height(21, 6), 1e-12 * height(21, 6));    // 2a: 6
  for (int k = 0; k <= 21; ++k) {
    if (!peaks.contains(k)) {
      EXPECT_EQ(g.g[k], 0.0) << "bin " << k;
    }
  }
}

TEST(PairDistribution, LatticeIsUnchangedByAnOffsetThatIsAMultipleOfTheSpacing) {
  const PairDistribution g0 = Lattice::g(0.0);
  const PairDistribution g3 = Lattice::g(3.0 * Lattice::a);
  ASSERT_EQ(g0.g.size(), g3.g.size());
  // The sheared image lattice coincides with the unsheared one: identical pair counts.
  for (std::size_t k = 0; k < g0.g.size(); ++k) EXPECT_EQ(g0.g[k], g3.g[k]) << "bin " << k;

  // Half a spacing moves the z images off the lattice: the shells change.
  const PairDistribution g_half = Lattice::g(0.5 * Lattice::a);
  bool differs = false;
  for (std::size_t k = 0; k < g0.g.size(); ++k) differs |= g0.g[k] != g_half.g[k];
  EXPECT_TRUE(differs);
}

TEST(PairDistribution, PlantedClustersAreFlocculatedAndUniformIsNot) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr int kClusters = 5, kPerCluster = 30, kUniform = 50;
  constexpr double kRadius = 0.005 * kL;  // every two members lie within 0.01 L: first bin
  const LeesEdwardsBox box{kSide, 0.3 * kSide};

  std::vector<Vec3> c = uniform_centers(rng, kUniform, kSide);
  const std::vector<Vec3> seeds = uniform_centers(rng, kClusters, kSide);
  for (const Vec3& s : seeds) {
    for (int m = 0; m < kPerCluster;) {
      const Vec3 d(u(rng), u(rng), u(rng));
      if (d.squaredNorm() > 1.0) continue;  // uniform in the unit ball
      c.push_back(s + kRadius * d);
      ++m;
    }
  }
  PairDistributionAccumulator acc(kSide, kL);
  acc.add_frame(c, box);
  const PairDistribution g = acc.result();

  // At least the 5 * C(30, 2) pairs inside clusters sit in the first bin.
  const double N = static_cast<double>(c.size());
  const double ideal = N * (N - 1) / 2 * shell_volume(0.0, g.bin_width) / std::pow(kSide, 3);
  const double planted = kClusters * kPerCluster * (kPerCluster - 1) / 2.0;
  EXPECT_GE(g_first_bin(g), planted / ideal);
  EXPECT_GT(g_first_bin(g), 1000.0);
  EXPECT_TRUE(is_flocculated(g));

  PairDistributionAccumulator uniform(kSide, kL);
  for (int f = 0; f < 50; ++f) uniform.add_frame(uniform_centers(rng, 200, kSide), box);
  EXPECT_LT(g_first_bin(uniform.result()), kFlocculatedThreshold);
  EXPECT_FALSE(is_flocculated(uniform.result()));
}

TEST(PoolRealisations, EqualsOneAccumulatorOverEveryFrameOfEveryRun) {
  // Two "runs" of 60 centres, 3 and 5 frames: pooling their results must give what one
  // accumulator fed all 8 frames gives (each frame of each run weighs the same). Same
  // arithmetic up to summation order: 1e-12 relative.
  std::mt19937_64 rng(11);
  const LeesEdwardsBox box{kSide, 0.4 * kSide};
  PairDistributionAccumulator run1(kSide, kL), run2(kSide, kL), all(kSide, kL);
  for (int f = 0; f < 8; ++f) {
    const std::vector<Vec3> c = uniform_centers(rng, 60, kSide);
    (f < 3 ? run1 : run2).add_frame(c, box);
    all.add_frame(c, box);
  }
  const std::vector<PairDistribution> parts = {run1.result(), run2.result()};
  const PairDistribution pooled = pool_realisations(parts);
  const PairDistribution expected = all.result();
  ASSERT_EQ(pooled.g.size(), expected.g.size());
  EXPECT_EQ(pooled.frames, 8);
  for (std::size_t k = 0; k < expected.g.size(); ++k) {
    EXPECT_EQ(pooled.pairs[k], expected.pairs[k]) << k;
    EXPECT_NEAR(pooled.ideal_pairs[k], expected.ideal_pairs[k], 1e-12 * expected.ideal_pairs[k]);
    EXPECT_NEAR(pooled.g[k], expected.g[k], 1e-12 * (1.0 + expected.g[k])) << k;
  }
  // One part pools to itself.
  const PairDistribution one = pool_realisations(std::span(parts).first(1));
  EXPECT_EQ(one.g, parts[0].g);
  EXPECT_EQ(one.g_error, parts[0].g_error);
}

TEST(PoolRealisations, ErrorIsTheSpreadBetweenTwoFrozenRuns) {
  // Two frozen runs of equal length: one holds no first-bin pair, the other one pair in each of
  // its 10 frames (ideal 0.5 per frame). Each run alone has zero frame-to-frame spread; pooled,
  // g = 10 / 10 = 1 and the standard error of the mean of g_1 = 0 and g_2 = 2 is |g_1 - g_2| / 2.
  PairDistribution a, b;
  for (PairDistribution* p : {&a, &b}) {
    p->fiber_length = kL;
    p->bin_width = 0.02 * kL;
    p->frames = 10;
    p->r_over_L = {0.01, 0.03};
    p->ideal_pairs = {5.0, 35.0};
    p->g_error = {0.0, 0.0};
  }
  a.pairs = {0, 35};
  a.g = {0.0, 1.0};
  b.pairs = {10, 35};
  b.g = {2.0, 1.0};
  const std::vector<PairDistribution> parts = {a, b};
  const PairDistribution pooled = pool_realisations(parts);
  EXPECT_DOUBLE_EQ(pooled.g[0], 1.0);
  EXPECT_DOUBLE_EQ(pooled.g_error[0], 1.0);
  EXPECT_DOUBLE_EQ(pooled.g[1], 1.0);
  EXPECT_DOUBLE_EQ(pooled.g_error[1], 0.0);
  EXPECT_EQ(pooled.frames, 20);

  PairDistribution other_bins = b;
  other_bins.bin_width = 0.04 * kL;
  EXPECT_THROW(pool_realisations(std::vector<PairDistribution>{a, other_bins}),
               std::invalid_argument);
  EXPECT_THROW(pool_realisations(std::vector<PairDistribution>{}), std::invalid_argument);
}

TEST(PairDistribution, PairCloseOnlyThroughTheShiftedZImageIsInTheFirstBin) {
  // Centre b sits below the top face, shifted by the offset in x: its z- image
  // b - (offset, 0, side) lies 0.5 b across and 1 b below a, which sits just above the bottom face.
  const double offset = 0.3 * kSide;
  const Vec3 a(10.0, 40.0, 0.5);
  const Vec3 b(10.0 + offset + 0.5, 40.0, kSide - 0.5);
  for (const auto& pair : {std::vector<Vec3>{a, b}, std::vector<Vec3>{b, a}}) {
    PairDistributionAccumulator acc(kSide, kL);
    acc.add_frame(pair, LeesEdwardsBox{kSide, offset});
    const PairDistribution g = acc.result();
    // One pair in the first shell: g_0 = V / V_0; nothing elsewhere.
    const double V_0 = shell_volume(0.0, g.bin_width);
    EXPECT_NEAR(g.g[0], std::pow(kSide, 3) / V_0, 1e-9 * std::pow(kSide, 3) / V_0);
    for (std::size_t k = 1; k < g.g.size(); ++k) EXPECT_EQ(g.g[k], 0.0) << "bin " << k;
    // Counting error of one pair: sqrt(1) / ideal count = g_0.
    EXPECT_DOUBLE_EQ(g.g_error[0], g.g[0]);
    // The counts behind it: one pair found, an ideal gas's V_0 / V expected.
    EXPECT_EQ(g.pairs[0], 1);
    EXPECT_NEAR(g.ideal_pairs[0], V_0 / std::pow(kSide, 3), 1e-12);
    for (std::size_t k = 1; k < g.pairs.size(); ++k) EXPECT_EQ(g.pairs[k], 0) << "bin " << k;
  }

  // Without the shift the nearest image of b is 0.3 side + 0.5 b away in x: not the first bin.
  PairDistributionAccumulator plain(kSide, kL);
  plain.add_frame(std::vector<Vec3>{a, b}, LeesEdwardsBox{kSide, 0.0});
  EXPECT_EQ(g_first_bin(plain.result()), 0.0);
}

TEST(ClosePairsKept, CountsThePairsThatStayCloseThroughTheShiftedImage) {
  const double radius = 0.1 * kL;
  // Pair (0, 1) is close only through the z image shifted by the offset (as above); pair (2, 3)
  // directly; 4 is far from everyone. In the last frame the offset has moved on by 0.2 side and
  // centre 1 with it (the same image), while 3 has left 2.
  const double offset = 0.3 * kSide;
  const std::vector<Vec3> first{{10.0, 40.0, 0.5},
                                {10.0 + offset + 0.5, 40.0, kSide - 0.5},
                                {100.0, 100.0, 100.0},
                                {100.0 + 0.5 * radius, 100.0, 100.0},
                                {160.0, 160.0, 40.0}};
  std::vector<Vec3> last = first;
  last[1].x() += 0.2 * kSide;
  last[3].x() += 2.0 * radius;
  const ClosePairsKept c = close_pairs_kept(first, LeesEdwardsBox{kSide, offset}, last,
                                            LeesEdwardsBox{kSide, offset + 0.2 * kSide}, radius);
  EXPECT_EQ(c.pairs, 2);
  EXPECT_DOUBLE_EQ(c.kept, 0.5);
  // Read with the first frame's offset, the moved image of 1 is far from 0: (0, 1) is lost too.
  EXPECT_DOUBLE_EQ(close_pairs_kept(first, LeesEdwardsBox{kSide, offset}, last,
                                    LeesEdwardsBox{kSide, offset}, radius).kept, 0.0);
  // No close pairs: nothing kept, not NaN.
  const std::vector<Vec3> apart{first[0], first[4]};
  const ClosePairsKept none =
      close_pairs_kept(apart, LeesEdwardsBox{kSide, 0.0}, apart, LeesEdwardsBox{kSide, 0.0}, radius);
  EXPECT_EQ(none.pairs, 0);
  EXPECT_EQ(none.kept, 0.0);
  EXPECT_THROW(close_pairs_kept(first, LeesEdwardsBox{kSide, 0.0}, apart,
                                LeesEdwardsBox{kSide, 0.0}, radius), std::invalid_argument);
  EXPECT_THROW(close_pairs_kept(first, LeesEdwardsBox{kSide, 0.0}, first,
                                LeesEdwardsBox{2.0 * kSide, 0.0}, radius), std::invalid_argument);
}

TEST(PairDistribution, FiberCentersAreTheMeansOfTheirSegments) {
  State s;
  s.segments_per_fiber = 3;
  s.r = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(4, 0, 0),
         Vec3(1, 1, 1), Vec3(1, 3, 1), Vec3(1, 5, 4)};
  s.q.assign(6, Quat::Identity());
  const std::vector<Vec3> c = fiber_centers(s);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(c[0].isApprox(Vec3(2, 0, 0)));
  EXPECT_TRUE(c[1].isApprox(Vec3(1, 3, 2)));
}

TEST(CentrePairsInBand, CountsThroughTheShiftedImageAgainstBruteForceOverImages) {
  // Random centres in a sheared box; the band count against a search over the 27 nearest
  // images of every pair (the minimum image below side/2 is unique, so both count each pair
  // once). The ideal count is N (N - 1)/2 times the shell's share of the box volume.
  const LeesEdwardsBox box{200.0, 57.0, 1.0};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, box.side);
  std::vector<Vec3> c;
  for (int k = 0; k < 120; ++k) c.emplace_back(u(rng), u(rng), u(rng));
  // A pair just across the sheared z face: (3, 0, -3) apart through the image, sqrt(18) b.
  c.push_back(Vec3(10.0, 50.0, 1.0));
  c.push_back(Vec3(10.0 + box.offset + 3.0, 50.0, box.side - 2.0));
  const double lo = 4.0, hi = 60.0;
  std::int64_t brute = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double best = 1e300;
      for (int nz = -1; nz <= 1; ++nz)
        for (int mx = -2; mx <= 2; ++mx)
          for (int my = -1; my <= 1; ++my) {
            const Vec3 d = c[j] - c[i] - nz * Vec3(box.offset, 0.0, box.side) -
                           Vec3(mx * box.side, my * box.side, 0.0);
            best = std::min(best, d.norm());
          }
      brute += best >= lo && best < hi ? 1 : 0;
    }
  const BandPairs b = centre_pairs_in_band(c, box, lo, hi);
  EXPECT_EQ(b.pairs, brute);
  const double n = static_cast<double>(c.size());
  EXPECT_NEAR(b.ideal, 0.5 * n * (n - 1) * 4.0 / 3.0 * std::numbers::pi * (hi * hi * hi - lo * lo * lo) /
                           std::pow(box.side, 3), 1e-12 * b.ideal);
  // The planted pair: inside [4, 60), outside [4.3, 60).
  EXPECT_EQ(centre_pairs_in_band(std::span(c).last(2), box, 4.0, 60.0).pairs, 1);
  EXPECT_EQ(centre_pairs_in_band(std::span(c).last(2), box, 4.3, 60.0).pairs, 0);
  EXPECT_THROW(centre_pairs_in_band(c, box, 10.0, 0.6 * box.side), std::invalid_argument);
  EXPECT_THROW(centre_pairs_in_band(std::span(c).first(1), box, 1.0, 2.0), std::invalid_argument);
}

TEST(TrailingBand, PoolsTheFramesWithinTheWindowBeforeEachFrame) {
  // Frames every 5 strain; a window of 10 pools frames k-2..k (strain 10 apart included), fewer
  // at the start; pairs and ideal counts are summed, not their ratios averaged.
  const std::vector<double> strain = {0, 5, 10, 15, 20};
  const std::vector<BandPairs> counts = {{1, 0.5}, {0, 0.5}, {3, 0.5}, {2, 1.0}, {0, 1.0}};
  const TrailingBand last = trailing_band(strain, counts, 4, 10.0);
  EXPECT_EQ(last.frames, 3);
  EXPECT_EQ(last.pooled.pairs, 5);
  EXPECT_DOUBLE_EQ(last.pooled.ideal, 2.5);
  EXPECT_EQ(last.from_strain, 10.0);
  const TrailingBand start = trailing_band(strain, counts, 1, 10.0);
  EXPECT_EQ(start.frames, 2);
  EXPECT_EQ(start.pooled.pairs, 1);
  const TrailingBand alone = trailing_band(strain, counts, 3, 0.0);  // the frame itself
  EXPECT_EQ(alone.frames, 1);
  EXPECT_EQ(alone.pooled.pairs, 2);
  EXPECT_THROW(trailing_band(strain, counts, 5, 10.0), std::invalid_argument);
  EXPECT_THROW(trailing_band(std::span(strain).first(4), counts, 0, 10.0), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim
