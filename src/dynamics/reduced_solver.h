// Reduced-coordinate, contact-space solve of one cluster (DESIGN §10; README "Numerical
// choices"). It solves the same linear problem as RowSystemSolver on the same rows, by another
// elimination order.
//
// Per ball-jointed fiber of N segments the unknowns are q_f = (v_0, w_0, ..., w_{N-1}), 3 + 3N of
// them. The joint rows J_a V_i + J_b V_{i+1} = target (constraints.h; J_b = (-t, ...)) give the
// segment velocities as an affine map of q,
//
//     V = T q + c,     v_{i+1} = v_i - l [p_i]x w_i - l [p_{i+1}]x w_{i+1} - target_{i,i+1},
//
// so the joints hold by construction (c carries their drift targets, round-off after
// Simulation::close_joints). The force balance R V = R V_free + J^T lambda (R = M^-1 per segment,
// V_free = V_inf + M f) projected on the joint-free motions T, with the implicit bending rows
// (J_b V = -c_b lambda_b) substituted, is one small dense SPD system per fiber:
//
//     A_f q_f = T^T R (V_free - c) + (J_c T)^T lambda_c,    A_f = T^T R T + sum_b (J_b T)^T (J_b T) / c_b,
//
// (for N_seg 5: 18 x 18, factorised by a dense Cholesky A_f = L L^T). The contact rows (stuck
// friction and implicit normal rows) are the only constraints left; with Z_f = L^-1 (J_c T)^T,
//
//     (W + C) lambda_c = target_c - J_c V_0,   W = sum_f Z_f^T Z_f,   V_0 = T A^-1 T^T R (V_free - c) + c,
//
// C the rows' compliances (the absolute one, plus the relative one times the row's diagonal of
// J M J^T, as in RowSystemSolver). W couples two contact rows that share a fiber: sparse, a dense
// block per fiber. It is factorised by a sparse LDL^T whose pattern (AMD order, elimination tree,
// value map) is kept while the cluster's rows couple the same fibers in the same order, and
// between factorisations W is solved by conjugate gradients on the kept factor, on the rules and
// epochs of ClusterFactorization (solver.h). Then
// q_f = A_f^-1 (T^T R (V_free - c) + (J_c T)^T lambda_f) and V = T q + c; the joint multipliers follow from each segment's
// force balance along the chain, the bending multipliers from their rows.
//
// Ball joints only: a cluster with pin rows stays on RowSystemSolver.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include "dynamics/constraints.h"
#include "dynamics/hydrodynamics.h"
#include "dynamics/solver.h"

namespace flocsim {

// Operation counts of the last solve (for bench/).
struct ContactSpaceCounts {
  int unknowns = 0;        // sum of 3 + 3N over the cluster's fibers
  int contact_rows = 0;    // rows of W
  long W_nonzeros = 0;     // lower triangle
  long L_nonzeros = 0;     // strict lower triangle of the factor
  double factor_flops = 0.0;  // sum over columns of (column count)^2: multiply-adds of the LDL^T
  double dense_flops = 0.0;   // multiply-adds of the per-fiber dense work
};

class ReducedClusterSolver {
 public:
  // Solves one cluster: `fibers` (their joint rows are rows[f * rows_per_fiber, ...) in the order
  // of append_joint_rows, with `rows_per_joint` rows per joint: 3 joint rows, then the implicit
  // bending rows) and the contact rows `contact_row_ids`. On entry V holds V_free of every
  // segment of the fibers; on return the solved velocities; lambda (indexed like rows) the
  // multipliers of every row of the cluster. Returns false if a system is singular.
  // `resolve`: the cluster of this solver's previous call (same fibers, M, rows and cache),
  // whose rows have changed only by being made dead (dead_row: a contact released by the
  // Coulomb law or the normal floor) and whose V_free changed (kinetic friction): the fibers'
  // matrices and W are kept, the released rows dropped from W, and only the right-hand sides
  // are new. The numbers are the same to round-off as a fresh solve's, and the same bit for bit
  // in every run that takes the same passes.
  bool solve(const std::vector<ConstraintRow>& rows, const std::vector<int>& fibers,
             int segments_per_fiber, int rows_per_joint, const std::vector<int>& contact_row_ids,
             const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
             std::vector<double>& lambda, ContactSpaceFactorization* cache = nullptr,
             bool resolve = false);

  // Off: every solve refactorises W (RowSystemSolver::set_iterative).
  void set_iterative(bool on) { iterate_ = on; }

  const SparseSolveTimes& times() const { return times_; }
  void reset_times() { times_ = {}; }
  const ContactSpaceCounts& counts() const { return counts_; }

 private:
  struct Fiber {
    int first_segment = 0;
    Eigen::MatrixXd T;  // 6N x n: segment velocities per unknown
    Eigen::VectorXd c;  // 6N: the joints' drift part of V
    Eigen::LLT<Eigen::MatrixXd> A;
    Eigen::VectorXd q;
    std::vector<int> contact_rows;  // local contact rows touching the fiber
    Eigen::MatrixXd G;              // (J_c T) for those rows, one per row
    Eigen::MatrixXd RT;             // 6N x n: R T
    Eigen::VectorXd rhs_targets;    // the bending rows' targets in q
    Eigen::VectorXd rhs;            // T^T R (V_free - c) + rhs_targets
    Eigen::MatrixXd W_f;            // G A^-1 G^T (lower triangle)
  };
  std::vector<Fiber> fibers_;
  std::vector<int> local_fiber_;  // global fiber -> local (-1: not in the cluster)
  SparseSolveTimes times_;
  ContactSpaceCounts counts_;
  std::vector<std::int64_t> key_;
  Eigen::VectorXd rhs_, solution_, residual_, preconditioned_, direction_, W_direction_;
  bool iterate_ = true;
  Eigen::MatrixXd A_, Z_;  // scratch
  std::vector<char> dead_;      // contact rows dead at the last solve
  Eigen::VectorXd lambda_f_;
  using Pattern = ContactSpaceFactorization::Pattern;
  Pattern* last_pattern_ = nullptr;  // of the last solve (kept by its cache)
  Pattern& pattern_for(ContactSpaceFactorization& cache, int contact_rows);
  bool refine(Pattern& pattern, ContactSpaceFactorization& cache);
};

}  // namespace flocsim
