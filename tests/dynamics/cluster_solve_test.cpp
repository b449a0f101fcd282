// The sparse cluster solve between factorisations (ClusterFactorization): conjugate gradients
// on a kept factor against the direct LDL^T, the budget that decides when to iterate, the
// fall-back to refactorising and the epoch reset. tests/io/floc_solve_test.cpp runs a real floc.
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "dynamics/simulation.h"
#include "dynamics/solver.h"

namespace flocsim {
namespace {

// A synthetic cluster over `segments` segments: 3 rows per neighbouring pair (a chain) and
// `extra` rows between random pairs (contacts), with random Jacobians, a random SPD mobility
// per segment and a small compliance on the contact rows, like the engine's.
struct SyntheticCluster {
  std::vector<ConstraintRow> rows;
  std::vector<int> ids;
  std::vector<SegmentMobility> M;
  std::vector<Vec6> V_free;
};

SyntheticCluster make_cluster(int segments, int extra, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, segments - 1);
  SyntheticCluster c;
  auto random_row = [&](int a, int b, double compliance) {
    ConstraintRow row;
    row.seg_a = a;
    row.seg_b = b;
    for (int k = 0; k < 6; ++k) {
      row.J_a[k] = u(rng);
      row.J_b[k] = u(rng);
    }
    row.target = u(rng);
    row.compliance = compliance;
    c.rows.push_back(row);
  };
  for (int s = 0; s + 1 < segments; ++s)
    for (int k = 0; k < 3; ++k) random_row(s, s + 1, 0.0);
  for (int k = 0; k < extra; ++k) {
    const int a = pick(rng);
    int b = pick(rng);
    if (b == a) b = (a + 1) % segments;
    random_row(std::min(a, b), std::max(a, b), 1e-3);
  }
  for (int s = 0; s < segments; ++s) {
    Mat3 X, Y;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        X(i, j) = u(rng);
        Y(i, j) = u(rng);
      }
    c.M.push_back({X * X.transpose() + Mat3::Identity(), Y * Y.transpose() + Mat3::Identity()});
    Vec6 v;
    for (int k = 0; k < 6; ++k) v[k] = u(rng);
    c.V_free.push_back(v);
  }
  for (int k = 0; k < static_cast<int>(c.rows.size()); ++k) c.ids.push_back(k);
  return c;
}

// Every Jacobian entry changed by a relative `amount` (the same pattern, new values).
void perturb(SyntheticCluster& c, double amount, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (ConstraintRow& row : c.rows)
    for (int k = 0; k < 6; ++k) {
      row.J_a[k] *= 1.0 + amount * u(rng);
      row.J_b[k] *= 1.0 + amount * u(rng);
    }
}

// Enough random contacts that the factor fills like a floc's.
constexpr int kContacts = 300;

// The Coulomb law releasing contacts k of a make_cluster(150, ...) cluster: their rows (after
// the chain's 3 x 149) become dead rows.
void release_contact_rows(SyntheticCluster& c, const std::vector<int>& released) {
  const int first_contact = 3 * 149;
  for (int k : released)
    c.rows[first_contact + k] =
        dead_row(c.rows[first_contact + k].seg_a, c.rows[first_contact + k].seg_b);
}

std::vector<double> solve(RowSystemSolver& solver, const SyntheticCluster& c,
                          ClusterFactorization& cache) {
  std::vector<double> lambda(c.rows.size(), 0.0);
  std::vector<Vec6> V = c.V_free;
  EXPECT_TRUE(solver.solve(c.rows, c.ids, c.M, V, lambda, -1, &cache));
  return lambda;
}

double max_relative_difference(const std::vector<double>& x, const std::vector<double>& y) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    diff = std::max(diff, std::abs(x[k] - y[k]));
    scale = std::max(scale, std::abs(y[k]));
  }
  return diff / scale;
}

TEST(ClusterSolve, ContactsAcrossTheClusterFillTheFactorAndAllowIterating) {
  const SyntheticCluster c = make_cluster(150, kContacts, 1);
  RowSystemSolver solver;
  ClusterFactorization kept;
  (void)solve(solver, c, kept);
  ASSERT_EQ(kept.patterns.size(), 1u);
  EXPECT_GE(kept.patterns[0]->iteration_budget, RowSystemSolver::kMinIterationBudget);
}

// A bare chain (no contacts) factorises with no fill, as cheaply as a few iterations would
// cost: it is refactorised on every solve.
TEST(ClusterSolve, AClusterWithLittleFillIsRefactorisedEveryTime) {
  SyntheticCluster c = make_cluster(150, 0, 1);
  RowSystemSolver solver;
  ClusterFactorization kept;
  (void)solve(solver, c, kept);
  EXPECT_LT(kept.patterns[0]->iteration_budget, RowSystemSolver::kMinIterationBudget);
  perturb(c, 0.01, 2);
  (void)solve(solver, c, kept);
  EXPECT_EQ(kept.factorizations, 2);
  EXPECT_EQ(kept.cg_iterations, 0);
}

TEST(ClusterSolve, ConjugateGradientsOnAKeptFactorMatchesTheDirectSolve) {
  SyntheticCluster c = make_cluster(150, kContacts, 1);
  RowSystemSolver solver;
  ClusterFactorization kept;
  (void)solve(solver, c, kept);
  ASSERT_EQ(kept.factorizations, 1);

  // The next "step": Jacobians moved by 1%, as a floc's do over a few steps.
  perturb(c, 0.01, 2);
  const std::vector<double> iterative = solve(solver, c, kept);
  ClusterFactorization fresh;
  const std::vector<double> direct = solve(solver, c, fresh);
  EXPECT_EQ(kept.factorizations, 1) << "solved by refactorising instead of iterating";
  EXPECT_GT(kept.cg_iterations, 0);
  EXPECT_LE(kept.cg_iterations, kept.patterns[0]->iteration_budget);
  // Stopped at a relative residual of kRelativeResidual (1e-8): 1e-5 leaves room for a
  // condition number of 1e3.
  EXPECT_LT(max_relative_difference(iterative, direct), 1e3 * RowSystemSolver::kRelativeResidual);
}

// A Coulomb re-solve within one evaluation turns the released contacts' rows into dead rows;
// the evaluation's own factor then solves it exactly through the inverse's columns of those rows
// (RowSystemSolver::solve_released), without refactorising.
TEST(ClusterSolve, ReleasedRowsAreSolvedWithTheSameEvaluationsFactor) {
  SyntheticCluster c = make_cluster(150, kContacts, 1);
  RowSystemSolver solver;
  ClusterFactorization kept;
  kept.last_evaluation = 7;
  (void)solve(solver, c, kept);
  ASSERT_EQ(kept.factorizations, 1);
  // Two passes of releases, as the Coulomb law makes them: 3 contact rows, then 2 more.
  const int first_contact = 3 * 149;
  for (const std::vector<int>& released : {std::vector<int>{5, 77, 210}, std::vector<int>{6, 150}}) {
    release_contact_rows(c, released);
    const std::vector<double> updated = solve(solver, c, kept);
    ClusterFactorization fresh;
    const std::vector<double> direct = solve(solver, c, fresh);
    EXPECT_EQ(kept.factorizations, 1) << "refactorised instead of updating";
    for (int k : released) EXPECT_EQ(updated[first_contact + k], 0.0);
    // Both are direct solves of the same system, one through a rank-|R| correction: they differ
    // by round-off amplified by the condition of Z_RR; 1e-9 leaves room for 1e5 of it.
    EXPECT_LT(max_relative_difference(updated, direct), 1e-9);
  }
  // The next evaluation's matrix is a new one: the correction does not apply to it.
  kept.last_evaluation = 8;
  perturb(c, 1.0, 3);
  const std::vector<double> next = solve(solver, c, kept);
  ClusterFactorization fresh;
  EXPECT_LT(max_relative_difference(next, solve(solver, c, fresh)), 1e-9);
  EXPECT_EQ(kept.factorizations, 2);
}

// A re-solve that only released rows zeroes them in the matrix it assembled (rows_only_released)
// instead of assembling it again: the matrix must be the one a fresh assembly gives, entry by
// entry (== makes no difference of the sign of zero, which no later sum or product shows), the
// multipliers those of the fresh solve; in a new evaluation it assembles again.
TEST(ClusterSolve, AReSolveThatOnlyReleasedRowsPatchesTheAssembledMatrix) {
  SyntheticCluster c = make_cluster(150, kContacts, 4);
  RowSystemSolver solver;
  ClusterFactorization kept;
  kept.last_evaluation = 3;
  (void)solve(solver, c, kept);
  auto solve_released_only = [&](ClusterFactorization& cache) {
    std::vector<double> lambda(c.rows.size(), 0.0);
    std::vector<Vec6> V = c.V_free;
    EXPECT_TRUE(solver.solve(c.rows, c.ids, c.M, V, lambda, -1, &cache, true));
    return lambda;
  };
  for (const std::vector<int>& released :
       {std::vector<int>{2, 40, 41, 299}, std::vector<int>{0, 150}}) {
    release_contact_rows(c, released);
    const std::vector<double> patched = solve_released_only(kept);
    ClusterFactorization fresh;
    const std::vector<double> direct = solve(solver, c, fresh);
    ASSERT_EQ(kept.patterns.size(), 1u);
    const Eigen::SparseMatrix<double>& A = kept.patterns[0]->A;
    const Eigen::SparseMatrix<double>& B = fresh.patterns[0]->A;
    ASSERT_EQ(A.nonZeros(), B.nonZeros());
    int differing = 0;
    for (Eigen::Index q = 0; q < A.nonZeros(); ++q) differing += A.valuePtr()[q] != B.valuePtr()[q];
    EXPECT_EQ(differing, 0) << "entries of the patched matrix that an assembly gives otherwise";
    EXPECT_LT(max_relative_difference(patched, direct), 1e-9);
  }
  // A new evaluation with new Jacobians: patching would keep the old numbers, so it assembles.
  kept.last_evaluation = 4;
  perturb(c, 0.5, 5);
  const std::vector<double> next = solve_released_only(kept);
  ClusterFactorization fresh;
  EXPECT_LT(max_relative_difference(next, solve(solver, c, fresh)), 1e-9);
}

// KeptPatternLDLT keeps the rows' patterns of L from its first factorisation and must otherwise
// be Eigen's SimplicialLDLT to the bit: the engine's trajectories are compared across builds bit
// for bit. Three factorisations of one pattern with new values each time, and a singular one.
TEST(ClusterSolve, KeptPatternFactorIsEigensBitForBit) {
  SyntheticCluster c = make_cluster(150, kContacts, 6);
  RowSystemSolver solver;
  Eigen::SparseMatrix<double> lower;
  Eigen::VectorXd b;
  KeptPatternLDLT kept;
  for (int round = 0; round < 3; ++round) {
    solver.assemble(c.rows, c.ids, c.M, c.V_free, lower, b);
    const Eigen::SparseMatrix<double> A = lower.transpose();  // the upper triangle, compressed
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
        eigen;
    eigen.analyzePattern(A);
    eigen.factorize(A);
    if (round == 0) kept.analyzePattern(A);
    kept.factorize(A);
    ASSERT_EQ(eigen.info(), Eigen::Success);
    ASSERT_EQ(kept.info(), Eigen::Success);
    const auto& L = eigen.matrixL().nestedExpression();
    const auto& K = kept.matrixL().nestedExpression();
    ASSERT_EQ(L.nonZeros(), K.nonZeros());
    int differing = 0;
    for (Eigen::Index q = 0; q < L.nonZeros(); ++q)
      differing += L.innerIndexPtr()[q] != K.innerIndexPtr()[q] ||
                   std::memcmp(&L.valuePtr()[q], &K.valuePtr()[q], sizeof(double)) != 0;
    EXPECT_EQ(differing, 0) << "round " << round;
    EXPECT_EQ(std::memcmp(eigen.vectorD().data(), kept.vectorD().data(),
                          sizeof(double) * static_cast<std::size_t>(A.rows())),
              0)
        << "round " << round;
    perturb(c, 0.2, 10 + round);
  }
  // A zero pivot: both report it.
  Eigen::SparseMatrix<double> Z(2, 2);
  Z.insert(0, 0) = 0.0;
  Z.insert(1, 1) = 1.0;
  Z.makeCompressed();
  KeptPatternLDLT singular;
  singular.analyzePattern(Z);
  singular.factorize(Z);
  EXPECT_EQ(singular.info(), Eigen::NumericalIssue);
}

TEST(ClusterSolve, AFactorTooStaleToConvergeIsReplaced) {
  SyntheticCluster c = make_cluster(150, kContacts, 1);
  RowSystemSolver solver;
  ClusterFactorization kept;
  (void)solve(solver, c, kept);
  // New Jacobian values altogether: the old factor is no preconditioner for them.
  perturb(c, 1.0, 3);
  const std::vector<double> replaced = solve(solver, c, kept);
  ClusterFactorization fresh;
  const std::vector<double> direct = solve(solver, c, fresh);
  EXPECT_EQ(kept.factorizations, 2);
  EXPECT_EQ(kept.cg_iterations, kept.patterns[0]->iteration_budget);
  EXPECT_EQ(replaced, direct);  // refactorised: the direct solve's own numbers
}

TEST(ClusterSolve, EpochStartDropsTheNumericStateButKeepsThePattern) {
  SyntheticCluster c = make_cluster(150, kContacts, 1);
  RowSystemSolver solver;
  ClusterFactorization kept;
  (void)solve(solver, c, kept);
  perturb(c, 0.01, 2);
  kept.start_epoch();
  const std::vector<double> after_epoch = solve(solver, c, kept);
  ClusterFactorization fresh;
  EXPECT_EQ(after_epoch, solve(solver, c, fresh));  // bit for bit: the kept pattern changes nothing
  EXPECT_EQ(kept.factorizations, 2);
  EXPECT_EQ(kept.patterns.size(), 1u);
  // A pattern unused through a whole epoch is dropped at the next.
  kept.start_epoch();
  kept.start_epoch();
  EXPECT_TRUE(kept.patterns.empty());
}

// Rows grouped as the engine's are: 6 per joint (3 position rows, 3 implicit torque rows) along
// a chain, 3 per contact (normal and two friction rows) between random segments.
SyntheticCluster make_grouped_cluster(int segments, int contacts, std::uint64_t seed) {
  SyntheticCluster c = make_cluster(segments, 3 * (segments - 1) + 3 * contacts, seed);
  int k = 0;
  for (int s = 0; s + 1 < segments; ++s)
    for (int r = 0; r < 6; ++r, ++k) {
      c.rows[k].seg_a = s;
      c.rows[k].seg_b = s + 1;
      c.rows[k].compliance = r < 3 ? 0.0 : 1e-3;
    }
  for (; k < static_cast<int>(c.rows.size()); k += 3)
    for (int r = 1; r < 3; ++r) {
      c.rows[k + r].seg_a = c.rows[k].seg_a;
      c.rows[k + r].seg_b = c.rows[k].seg_b;
    }
  return c;
}

// Large clusters are ordered by AMD on the graph of row groups (rows of one segment pair).
// The order must keep a group's rows together, fill the factor about as little as AMD on the
// rows does, and give the multipliers of the assembled system.
TEST(ClusterSolve, GroupOrderingKeepsGroupsTogetherFillsLikeTheRowOrderingAndSolves) {
  const SyntheticCluster c = make_grouped_cluster(300, 150, 4);
  ASSERT_GE(c.rows.size(), 400u) << "below the size that is ordered by AMD";
  RowSystemSolver solver;
  ClusterFactorization kept;
  const std::vector<double> lambda = solve(solver, c, kept);
  ASSERT_EQ(kept.patterns.size(), 1u);
  const auto& pattern = *kept.patterns[0];
  for (std::size_t k = 1; k < c.rows.size(); ++k) {
    if (c.rows[k].seg_a == c.rows[k - 1].seg_a && c.rows[k].seg_b == c.rows[k - 1].seg_b) {
      EXPECT_EQ(pattern.new_of_row[k], pattern.new_of_row[k - 1] + 1) << "row " << k;
    }
  }

  Eigen::SparseMatrix<double> A_lower;
  Eigen::VectorXd b;
  solver.assemble(c.rows, c.ids, c.M, c.V_free, A_lower, b);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> rows_amd(
      A_lower);
  ASSERT_EQ(rows_amd.info(), Eigen::Success);
  const auto fill = [](const auto& ldlt) {
    return static_cast<double>(ldlt.matrixL().nestedExpression().nonZeros());
  };
  // AMD is a heuristic, so the orders need not fill alike: here they fill the same to 1e-4,
  // while one node per group, blind to the joints' 6 rows against the contacts' 3, fills 38 %
  // more. 15 % leaves room for tie-breaking and rejects that.
  EXPECT_LT(fill(pattern.ldlt), 1.15 * fill(rows_amd));

  const Eigen::VectorXd x =
      Eigen::Map<const Eigen::VectorXd>(lambda.data(), static_cast<Eigen::Index>(lambda.size()));
  const Eigen::VectorXd residual = b - A_lower.selfadjointView<Eigen::Lower>() * x;
  // LDL^T of a well-conditioned SPD system: round-off, far below 1e-9.
  EXPECT_LT(residual.norm(), 1e-9 * b.norm());
}

}  // namespace
}  // namespace flocsim
