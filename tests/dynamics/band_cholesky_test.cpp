// The band Cholesky of lone fibers: one band against a dense solve, and bands factorised side by
// side (factorize_and_solve_together, RowSystemSolver::solve_chains) against one at a time, bit
// for bit, since the engine's trajectories must not depend on how lone fibers are grouped.
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "dynamics/band_cholesky.h"
#include "dynamics/solver.h"

namespace flocsim {
namespace {

// A random symmetric positive definite band matrix (diagonally dominant), and its dense copy.
BandCholesky random_band(int n, int w, std::uint64_t seed, Eigen::MatrixXd* dense = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BandCholesky band;
  band.reset(n, w);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - band.bandwidth()); j < i; ++j) A(i, j) = A(j, i) = u(rng);
  for (int i = 0; i < n; ++i) A(i, i) = 2.0 * band.bandwidth() + 1.0 + u(rng);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - band.bandwidth()); j <= i; ++j) band.at(i, j) = A(i, j);
  if (dense) *dense = A;
  return band;
}

bool same_bits(const std::vector<double>& x, const std::vector<double>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
}

TEST(BandCholesky, SolvesLikeADenseFactorisation) {
  Eigen::MatrixXd A;
  BandCholesky band = random_band(24, 11, 1, &A);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(24, -1.0, 2.0);
  std::vector<double> x(b.data(), b.data() + b.size());
  ASSERT_TRUE(band.factorize());
  band.solve(x.data());
  const Eigen::VectorXd expected = A.llt().solve(b);
  // Both are backward stable on a matrix of condition ~3: 1e-12 leaves 1e4 ulp of room.
  for (int i = 0; i < 24; ++i) EXPECT_NEAR(x[i], expected[i], 1e-12 * expected.norm());
}

TEST(BandCholesky, BandsSideBySideGiveEachBandsOwnBits) {
  for (int count = 1; count <= BandCholesky::kMaxTogether; ++count) {
    std::vector<BandCholesky> alone, together;
    std::vector<std::vector<double>> x_alone, x_together;
    for (int b = 0; b < count; ++b) {
      alone.push_back(random_band(24, 11, 100 + b));
      together.push_back(alone.back());
      std::vector<double> rhs(24);
      for (int i = 0; i < 24; ++i) rhs[i] = std::sin(1.0 + i + 7.0 * b);
      x_alone.push_back(rhs);
      x_together.push_back(rhs);
    }
    // One band that is not positive definite: it fails alone, and must fail together without
    // touching the others.
    if (count >= 3) alone[1].at(5, 5) = together[1].at(5, 5) = -1.0;
    std::vector<const BandCholesky*> bands;
    std::vector<double*> x;
    for (int b = 0; b < count; ++b) {
      bands.push_back(&together[b]);
      x.push_back(x_together[b].data());
    }
    bool ok[BandCholesky::kMaxTogether];
    std::vector<double> scratch;
    BandCholesky::factorize_and_solve_together(bands.data(), count, x.data(), ok, scratch);
    for (int b = 0; b < count; ++b) {
      const bool ok_alone = alone[b].factorize();
      if (ok_alone) alone[b].solve(x_alone[b].data());
      EXPECT_EQ(ok[b], ok_alone) << count << " bands, band " << b;
      if (ok_alone) {
        EXPECT_TRUE(same_bits(x_together[b], x_alone[b])) << count << " bands, band " << b;
      }
    }
  }
}

TEST(BandCholesky, BandsOfDifferentShapesAreRefused) {
  BandCholesky a = random_band(24, 11, 1), b = random_band(18, 11, 2);
  const BandCholesky* bands[] = {&a, &b};
  std::vector<double> xa(24, 1.0), xb(18, 1.0), scratch;
  double* x[] = {xa.data(), xb.data()};
  bool ok[2];
  EXPECT_THROW(BandCholesky::factorize_and_solve_together(bands, 2, x, ok, scratch),
               std::invalid_argument);
}

// solve_chains against solve(), row for row: random chains of 4 joints, 6 rows each (the
// position and bending rows of a ball-jointed 5-segment fiber).
TEST(BandCholesky, ChainsSolvedTogetherMatchOneByOneBitForBit) {
  constexpr int kRowsPerJoint = 6, kJoints = 4, kChains = 4;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ConstraintRow> rows;
  std::vector<SegmentMobility> M;
  std::vector<Vec6> V_free;
  for (int c = 0; c < kChains; ++c) {
    const int first_segment = c * (kJoints + 1);
    for (int j = 0; j < kJoints; ++j)
      for (int k = 0; k < kRowsPerJoint; ++k) {
        ConstraintRow row;
        row.seg_a = first_segment + j;
        row.seg_b = first_segment + j + 1;
        for (int e = 0; e < 6; ++e) {
          row.J_a[e] = u(rng);
          row.J_b[e] = u(rng);
        }
        row.target = u(rng);
        rows.push_back(row);
      }
    for (int s = 0; s <= kJoints; ++s) {
      Mat3 X, Y;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          X(i, j) = u(rng);
          Y(i, j) = u(rng);
        }
      M.push_back({X * X.transpose() + Mat3::Identity(), Y * Y.transpose() + Mat3::Identity()});
      Vec6 v;
      for (int e = 0; e < 6; ++e) v[e] = u(rng);
      V_free.push_back(v);
    }
  }
  const int rows_per_chain = kRowsPerJoint * kJoints, band_width = 2 * kRowsPerJoint - 1;
  RowSystemSolver solver;
  std::vector<Vec6> V_alone = V_free, V_together = V_free;
  std::vector<double> lambda_alone(rows.size(), 0.0), lambda_together(rows.size(), 0.0);
  int first_row[kChains];
  for (int c = 0; c < kChains; ++c) {
    first_row[c] = c * rows_per_chain;
    std::vector<int> ids(rows_per_chain);
    for (int r = 0; r < rows_per_chain; ++r) ids[r] = first_row[c] + r;
    ASSERT_TRUE(solver.solve(rows, ids, M, V_alone, lambda_alone, band_width));
  }
  bool ok[kChains];
  solver.solve_chains(rows, first_row, kChains, rows_per_chain, M, V_together, lambda_together,
                      band_width, ok);
  for (int c = 0; c < kChains; ++c) EXPECT_TRUE(ok[c]);
  EXPECT_TRUE(same_bits(lambda_together, lambda_alone));
  EXPECT_EQ(std::memcmp(V_together.data(), V_alone.data(), V_alone.size() * sizeof(Vec6)), 0);
}

}  // namespace
}  // namespace flocsim
