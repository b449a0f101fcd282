// The constraint solver (DESIGN §4.7; paper Eqs. 1, 2, 8).
//
// Inertialess dynamics: for each segment the generalised velocity V = (v, w) is
//
//     V = V_inf + M (f + J^T lambda),        M = blockdiag(A^-1, C^-1)  (the mobility),
//
// V_inf the free-segment velocity in shear (including C^-1 H:E_inf), f the known loads (normal
// contact, bending/twisting, sliding friction) and lambda the constraint forces of the rows of
// constraints.h (joints X_i, pin hinges, stuck contacts). Rows demand J V = target, so
//
//     (J M J^T) lambda = target - J (V_inf + M f),        target = -beta g / dt for joints.
//
// J M J^T is symmetric positive definite. A fiber without stuck contacts is block tridiagonal in
// joint order and is solved by a band Cholesky in O(N_seg) (lone fibers of one length side by
// side in vector lanes, solve_chains, with the arithmetic of one at a time); fibers coupled by
// stuck contacts form a cluster solved together by a sparse LDL^T. Solving per cluster keeps the
// cost linear in the number of fibers when clusters are small and makes each cluster's result
// independent of the others (and therefore of the thread count).
//
// A cluster's sparse solve takes the cheapest of three exact-to-tolerance routes
// (RowSystemSolver::solve_sparse): after a factorisation in the same evaluation, where the
// Coulomb law has only released rows, the released rows' columns of the factored inverse
// (solve_released); for a floc whose factor of an earlier step of the epoch is kept, conjugate
// gradients preconditioned with it (refine); otherwise a numeric factorisation on the kept
// symbolic pattern. All stop at, or are checked against, a relative residual of
// kRelativeResidual.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/SparseCholesky>

#include "dynamics/band_cholesky.h"
#include "dynamics/constraints.h"
#include "dynamics/hydrodynamics.h"

namespace flocsim {

inline Vec6 apply_mobility(const SegmentMobility& M, const Vec6& f) {
  Vec6 V;
  V.head<3>() = M.A_inv * f.head<3>();
  V.tail<3>() = M.C_inv * f.tail<3>();
  return V;
}

// Eigen's simplicial LDL^T (natural order, upper triangle given) whose numeric factorisation
// keeps the nonzero pattern of each row of L. Eigen's up-looking algorithm finds row k's pattern
// on every factorisation by climbing the elimination tree from each entry of A's column k; the
// pattern depends on A's structure only, so it is found on the first factorisation after
// analyzePattern() and kept. Otherwise factorize() is Eigen's factorize_preordered<true>,
// operation for operation, so the factor is Eigen's to the bit (ClusterSolve tests it); where the
// clusters are small (a homogeneous suspension's pairs) the climb was a large part of the cost.
class KeptPatternLDLT
    : public Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper,
                                   Eigen::NaturalOrdering<int>> {
 public:
  void analyzePattern(const Eigen::SparseMatrix<double>& a);
  void factorize(const Eigen::SparseMatrix<double>& a);

 private:
  using Base = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper,
                                     Eigen::NaturalOrdering<int>>;
  std::vector<int> row_start_, row_pattern_;  // row k of L: row_pattern_[row_start_[k] ...]
  std::vector<double> y_;                     // the sparse triangular solve's scatter
};

// The sparse LDL^T of one cluster, kept from step to step by the caller (Simulation keeps one
// per cluster, so what a cluster's solve reuses does not depend on which thread solves it).
//
// Symbolic part: the pattern of J M J^T depends only on which segments each row couples, so a
// cluster whose rows couple the same segment pairs in the same order (a floc from one step to
// the next, or the same step re-solved after the Coulomb law released a contact, whose rows then
// stay as dead rows) reuses its fill-reducing order, elimination tree and assembly map. The
// numbers do not depend on whether a pattern was kept.
//
// Numeric part: a floc's J M J^T changes by O(gammadot dt) per step, so a factor made a few
// steps ago is a preconditioner that conjugate gradients converges with in a few iterations
// (each one pair of triangular solves). Clusters whose factorisation costs much more than an
// iteration (the fill of a dense floc; RowSystemSolver::iteration_budget) are solved that way,
// started from the pattern's previous multipliers (a step's first solve from those of the two
// steps before, extrapolated linearly), and refactorised when conjugate gradients has
// not converged within the budget. Sparse clusters with little fill are refactorised every
// time. The numbers depend on the factor and the start, so both are dropped on a fixed schedule
// of steps (start_epoch()): a run resumed at an epoch boundary repeats the uninterrupted run bit
// for bit.
struct ClusterFactorization {
  // Steps between start_epoch() calls (Simulation::step calls it when step % kEpochSteps == 0).
  static constexpr int kEpochSteps = 100;

  // One pattern the cluster has had.
  struct Pattern {
    std::vector<std::pair<int, int>> key;  // (seg_a, seg_b) of every row, in order
    std::uint64_t key_hash = 0;            // FNV-1a of key, compared first
    std::vector<int> new_of_row;           // fill-reducing order: position of each row
    std::vector<int> value_of_term;        // value slot of each product of the incidence sweep
    std::vector<int> value_of_diagonal;    // value slot of each row's diagonal
    Eigen::SparseMatrix<double> A;         // J M J^T + compliances, permuted, upper triangle
    KeptPatternLDLT ldlt;
    Eigen::SparseMatrix<double, Eigen::RowMajor> L_by_row;  // ldlt's L by rows, for solve_in_place
    std::vector<int> by_row_of_entry;  // position in L_by_row of each stored entry of ldlt's L
    int iteration_budget = -1;      // conjugate-gradient iterations a solve may take (-1: unknown)
    bool factored = false;          // ldlt holds the factor of an A of this epoch
    bool factored_in_an_earlier_epoch = false;  // (for counting why a factorisation is made)
    Eigen::VectorXd last_solution;  // permuted multipliers of the last solve of this epoch
    long last_solution_evaluation = -1;  // the owner's evaluation that made last_solution
    Eigen::VectorXd earlier_solution;    // the last one of the evaluation before that
    long earlier_solution_evaluation = -1;
    bool used = true;               // in this epoch
    // Rows released since the factorisation (see RowSystemSolver::solve_released), valid while
    // factor_evaluation is the owner's current evaluation.
    long factor_evaluation = -1;         // ClusterFactorization::last_evaluation when factored
    std::vector<char> live;  // per permuted row: live in the factored A and not released since
    std::vector<int> released;             // permuted rows live then and dead now
    Eigen::MatrixXd released_columns;      // A^-1 e_r of each released row r (A: the factored)
    int release_budget = -1;  // released rows worth their solves against a factorisation
    // The assembled A, while assembled_evaluation is the owner's current evaluation: which of its
    // permuted rows were live then (a re-solve that only released rows patches A instead of
    // assembling it again), and the upper triangle's slots by row (built on the first patch).
    long assembled_evaluation = -1;
    std::vector<char> assembled_live;
    std::vector<int> upper_row_start, upper_row_slot;

    // After ldlt.factorize(): copies L by rows. solve_in_place needs it. The structure of L is
    // the pattern's, so it is transposed on the first factorisation only; later ones move values.
    void keep_rows_of_factor();
    // x <- A^-1 x with the kept factor.
    void solve_in_place(Eigen::VectorXd& x) const;
  };
  std::vector<std::unique_ptr<Pattern>> patterns;
  long last_evaluation = 0;  // owner's evaluation counter at the last use
  // Counted by the solves since the owner last zeroed them (Simulation: every evaluation).
  long factorizations = 0, cg_iterations = 0;
  // Why each of the factorisations was made: the rows' pattern had no factor yet (a contact came
  // or went, or the cluster is new), the epoch dropped the factor of a pattern that had one, or
  // the kept factor no longer served (conjugate gradients over its budget, a released row's
  // columns over theirs, or a pattern refactorised every time because its factor is cheap).
  long factorizations_new_pattern = 0, factorizations_new_epoch = 0, factorizations_stale = 0;

  // Drops the numeric state and the patterns unused in the epoch that ends.
  void start_epoch();
};

// Time a solver spent in each part of its sparse solves since it was built or reset [s].
struct SparseSolveTimes {
  double pattern = 0.0;        // fill-reducing order, assembly map, symbolic analysis
  double assembly = 0.0;       // J M J^T into the kept pattern, right-hand side
  double factorization = 0.0;  // numeric LDL^T
  double iteration = 0.0;      // triangular solves and conjugate gradients on the factor
};

// Per-thread scratch space; reused across solves to avoid allocation in the time step.
class RowSystemSolver {
 public:
  // Solves the rows `row_ids` (of `rows`) for their multipliers and adds M J^T lambda to V.
  // On entry V holds V_free = V_inf + M f of every segment touched; lambda is indexed like rows.
  // `band_width` >= 0: the rows are one fiber's joints in chain order with that half-bandwidth
  // (band Cholesky); -1: general sparse LDL^T, reusing and updating `cache` (none: a fresh one).
  // `rows_only_released`: these are the rows of this cluster's previous solve in the same
  // evaluation (cache->last_evaluation), unchanged but for rows turned into dead rows since (a
  // Coulomb or normal-floor re-solve); the sparse solve then zeroes those rows of the matrix it
  // assembled instead of assembling it again. The numbers are those of an assembly.
  // Returns false if the system is singular.
  bool solve(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
             const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
             std::vector<double>& lambda, int band_width, ClusterFactorization* cache = nullptr,
             bool rows_only_released = false);

  // Lone fibers' joint rows: chain c is rows [first_row[c], first_row[c] + rows_per_chain), one
  // fiber's in chain order, solved as solve() with band_width solves them, to the same bits,
  // with the chains' band factorisations side by side
  // (BandCholesky::factorize_and_solve_together). At most BandCholesky::kMaxTogether chains;
  // ok[c] receives what solve() would return for chain c.
  void solve_chains(const std::vector<ConstraintRow>& rows, const int* first_row, int count,
                    int rows_per_chain, const std::vector<SegmentMobility>& M,
                    std::vector<Vec6>& V, std::vector<double>& lambda, int band_width, bool* ok);

  // Off: every sparse solve refactorises (for measuring the iterative path against it).
  void set_iterative(bool on) { iterate_ = on; }

  const SparseSolveTimes& times() const { return times_; }
  void reset_times() { times_ = {}; }

  // Conjugate gradients on a kept factor needs ~9 iterations on a floc (bench/README.md): it is
  // tried on clusters whose iteration budget allows at least kMinIterationBudget, for at most
  // kMaxIterations. Measured (one thread): the 93-fiber floc of a 2 L box at strain 150, budget
  // 15, 13-16 ms per step refactorising every solve against 5.8 ms; a 111-fiber cluster at
  // strain 4 has little fill (budget 1) and is refactorised every time.
  static constexpr int kMinIterationBudget = 8;
  static constexpr int kMaxIterations = 15;
  // Relative residual |b - A lambda| / |b|. A residual of 1e-8 moves a segment by ~1e-8 of its
  // step, far below the time-stepping error (1e-2 b over a strain of 0.2, bench/README.md), and
  // costs 0.6 of the iterations and factorisations of 1e-12 on the 2 L floc. Stuck-contact rows
  // touching at nearly equivalent points give eigenvalues ~kStuckContactCompliance (1e-9) of the
  // diagonal, along which a residual of 1e-8 leaves the split of a load undetermined, so the
  // Coulomb decisions part from the direct solve's within a step (at 1e-12 they do not, over
  // hundreds of steps). Fig. 3(a) over eight seeds a side leans more flocculated at 1e-12 at
  // |z| < 2, undecided (bench/README.md, "The solves' tolerance").
  static constexpr double kRelativeResidual = 1e-8;

  // The same system, (J M J^T + compliances) lambda = target - J V (lower triangle), without
  // solving it: for measuring other solvers against this one (bench/).
  void assemble(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
                const std::vector<SegmentMobility>& M, const std::vector<Vec6>& V,
                Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b);

 private:
  // Incidence, M J^T and the right-hand side of `row_ids`; release() undoes the segment map.
  void prepare(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
               const std::vector<SegmentMobility>& M, const std::vector<Vec6>& V);
  void fill_sparse(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
                   Eigen::SparseMatrix<double>& A);
  void release();
  void build_incidence(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
                       int segment_count);
  std::vector<int> local_of_segment_;        // global segment -> local slot (-1 = untouched)
  std::vector<int> touched_segments_;
  std::vector<std::vector<int>> incidence_;  // local segment -> local rows (2k + slot)
  std::vector<Vec6> MJ_;                     // M_a J_a^T, M_b J_b^T per local row (2 per row)
  std::vector<double> rhs_;
  BandCholesky band_;
  // solve_chains: each chain's rows, band, M J^T and right-hand side (then solution).
  std::vector<std::vector<int>> chain_row_ids_;
  std::vector<BandCholesky> chain_band_;
  std::vector<std::vector<Vec6>> chain_MJ_;
  std::vector<std::vector<double>> chain_rhs_;
  std::vector<double> chain_lanes_;  // BandCholesky::factorize_and_solve_together's scratch
  // The band of the rows prepared last (prepare): J M J^T with its compliances.
  void assemble_band(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
                     int band_width, BandCholesky& band);
  std::vector<Eigen::Triplet<double>> triplets_;

  using Pattern = ClusterFactorization::Pattern;
  Pattern& pattern_for(ClusterFactorization& cache, const std::vector<ConstraintRow>& rows,
                       const std::vector<int>& row_ids);
  bool solve_sparse(const std::vector<ConstraintRow>& rows, const std::vector<int>& row_ids,
                    ClusterFactorization& cache, bool rows_only_released);
  // Dead rows of `rows` that were live when sym.A was assembled: their entries zeroed, their
  // diagonal 1, as an assembly gives them.
  void zero_released_rows(Pattern& sym, const std::vector<ConstraintRow>& rows,
                          const std::vector<int>& row_ids);
  // The same evaluation's factor after some of its rows were released (dead rows now): exact
  // through the inverse's columns of the released rows; false where not applicable.
  bool solve_released(Pattern& pattern, const std::vector<ConstraintRow>& rows,
                      const std::vector<int>& row_ids, ClusterFactorization& cache);
  // Preconditioned conjugate gradients on pattern.A, from solution_; true if converged.
  bool refine(Pattern& pattern, ClusterFactorization& cache);
  static int iteration_budget(const Pattern& pattern, int n);
  static double factorization_multiply_adds(const Pattern& pattern);
  // Fill-reducing order of the rows of key_: AMD on the graph of row groups (solver.cpp).
  void order_by_groups(std::vector<int>& new_of_row);
  static constexpr int kRowsPerNode = 3;  // AMD nodes per group: rows / 3, at least 1
  std::vector<int> group_of_row_, group_first_row_, group_first_node_, node_group_, group_scratch_;
  std::vector<char> group_placed_;
  // Building a pattern: the sweep's (row, column) per product, their order by column, and the
  // compressed columns of the permuted upper triangle.
  std::vector<int> term_row_, term_col_, term_order_, term_scratch_, bucket_, outer_, inner_;
  // Ordering of the sparse LDL^T, by cluster size. Natural order (rows fiber by fiber, contact
  // rows last) fills only the contact block and needs no ordering pass: best for the small
  // clusters of a homogeneous suspension. In a floc the contact block fills badly under it and
  // AMD wins. Measured on fixed states (one thread): a 98-fiber cluster of 160 fibers at strain 4,
  // natural 3.5 ms/step against AMD 3.0; the 63-fiber floc of the 68-fiber Fig. 3(a) system at
  // strain 20, natural 3.2 against AMD 2.7; freshly placed 160 fibers (clusters of <= 10 fibers),
  // natural 0.70 against AMD 0.88.
  static constexpr int kAmdFromRows = 400;
  bool iterate_ = true;
  SparseSolveTimes times_;
  std::vector<std::pair<int, int>> key_;
  Eigen::VectorXd permuted_rhs_, solution_, residual_, preconditioned_, direction_, A_direction_;
};

}  // namespace flocsim
