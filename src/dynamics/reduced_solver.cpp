#include "dynamics/reduced_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace flocsim {

namespace {
using Clock = std::chrono::steady_clock;
void lap(Clock::time_point& t, double& total) {
  const auto now = Clock::now();
  total += std::chrono::duration<double>(now - t).count();
  t = now;
}
}  // namespace

void ContactSpaceFactorization::start_epoch() {
  std::erase_if(patterns, [](const std::unique_ptr<Pattern>& p) { return !p->used; });
  for (auto& p : patterns) {
    p->factored = false;
    p->last_solution.resize(0);
    p->used = false;
  }
}

// The lower triangle of W + C has an entry (r, s) wherever contact rows r >= s share a fiber;
// the fiber sweep of solve() visits them in a fixed order, whose value slots are kept here.
ReducedClusterSolver::Pattern& ReducedClusterSolver::pattern_for(ContactSpaceFactorization& cache,
                                                                 int contact_rows) {
  for (auto& entry : cache.patterns)
    if (entry->key == key_) {
      entry->used = true;
      return *entry;
    }
  auto entry = std::make_unique<Pattern>();
  Pattern& sym = *entry;
  sym.key = key_;
  std::vector<Eigen::Triplet<double>> triplets;
  for (int k = 0; k < contact_rows; ++k) triplets.emplace_back(k, k, 0.0);
  for (const Fiber& fiber : fibers_) {
    const int m = static_cast<int>(fiber.contact_rows.size());
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= i; ++j)
        triplets.emplace_back(fiber.contact_rows[i], fiber.contact_rows[j], 0.0);
  }
  sym.W.resize(contact_rows, contact_rows);
  sym.W.setFromTriplets(triplets.begin(), triplets.end());  // compressed, rows sorted per column
  const int* outer = sym.W.outerIndexPtr();
  const int* inner = sym.W.innerIndexPtr();
  auto slot = [&](int row, int col) {
    return static_cast<int>(std::lower_bound(inner + outer[col], inner + outer[col + 1], row) - inner);
  };
  sym.value_of_term.clear();
  for (const Fiber& fiber : fibers_) {
    const int m = static_cast<int>(fiber.contact_rows.size());
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= i; ++j)
        sym.value_of_term.push_back(slot(fiber.contact_rows[i], fiber.contact_rows[j]));
  }
  sym.value_of_diagonal.resize(contact_rows);
  for (int k = 0; k < contact_rows; ++k) sym.value_of_diagonal[k] = slot(k, k);
  sym.ldlt.analyzePattern(sym.W);
  cache.patterns.push_back(std::move(entry));
  return sym;
}

// Preconditioned conjugate gradients on W + C from solution_, as RowSystemSolver::refine.
bool ReducedClusterSolver::refine(Pattern& sym, ContactSpaceFactorization& cache) {
  const double b_norm = rhs_.norm();
  if (b_norm == 0.0) {
    solution_.setZero();
    return true;
  }
  const auto W = sym.W.selfadjointView<Eigen::Lower>();
  const double tolerance = RowSystemSolver::kRelativeResidual * b_norm;
  residual_ = rhs_ - W * solution_;
  preconditioned_ = sym.ldlt.solve(residual_);
  direction_ = preconditioned_;
  double rz = residual_.dot(preconditioned_);
  for (int it = 0;; ++it) {
    if (residual_.norm() <= tolerance) return true;
    if (it == sym.iteration_budget) return false;
    ++cache.cg_iterations;
    W_direction_ = W * direction_;
    const double curvature = direction_.dot(W_direction_);
    if (!(curvature > 0.0) || !(rz > 0.0)) return false;  // breakdown: refactorise
    const double alpha = rz / curvature;
    solution_ += alpha * direction_;
    residual_ -= alpha * W_direction_;
    preconditioned_ = sym.ldlt.solve(residual_);
    const double rz_next = residual_.dot(preconditioned_);
    direction_ = preconditioned_ + (rz_next / rz) * direction_;
    rz = rz_next;
  }
}

bool ReducedClusterSolver::solve(const std::vector<ConstraintRow>& rows,
                                 const std::vector<int>& fibers, int segments_per_fiber,
                                 int rows_per_joint, const std::vector<int>& contact_row_ids,
                                 const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
                                 std::vector<double>& lambda, ContactSpaceFactorization* cache,
                                 bool resolve) {
  auto clock = Clock::now();
  resolve = resolve && cache && last_pattern_ && static_cast<int>(fibers_.size()) == static_cast<int>(fibers.size()) &&
            static_cast<int>(dead_.size()) == static_cast<int>(contact_row_ids.size());
  const int N = segments_per_fiber, n = 3 + 3 * N;
  const int rows_per_fiber = rows_per_joint * (N - 1);
  const int nf = static_cast<int>(fibers.size());
  const int m = static_cast<int>(contact_row_ids.size());
  const int total_fibers = static_cast<int>(M.size()) / N;
  if (static_cast<int>(local_fiber_.size()) < total_fibers) local_fiber_.resize(total_fibers, -1);
  fibers_.resize(nf);
  counts_ = {};
  counts_.unknowns = n * nf;
  counts_.contact_rows = m;

  // Per fiber: T, c, A_f and its Cholesky, the contact-free q_0 (in q) and V_0 (in V).
  std::vector<Vec6> V_free(static_cast<std::size_t>(nf) * N);
  for (int lf = 0; lf < nf; ++lf) {
    Fiber& fiber = fibers_[lf];
    const int f = fibers[lf], first = f * N, base = f * rows_per_fiber;
    local_fiber_[f] = lf;
    for (int i = 0; i < N; ++i) V_free[lf * N + i] = V[first + i];
    if (resolve) {  // only V_free changed: rhs = (R T)^T (V_free - c) + the bending targets' part
      fiber.rhs = fiber.rhs_targets;
      for (int i = 0; i < N; ++i)
        fiber.rhs.noalias() +=
            fiber.RT.middleRows<6>(6 * i).transpose() * (V[first + i] - fiber.c.segment<6>(6 * i));
      fiber.q = fiber.A.solve(fiber.rhs);
      continue;
    }
    fiber.first_segment = first;
    fiber.T.setZero(6 * N, n);
    fiber.c.setZero(6 * N);
    fiber.T.block<3, 3>(0, 0).setIdentity();
    for (int i = 0; i < N; ++i) fiber.T.block<3, 3>(6 * i + 3, 3 + 3 * i).setIdentity();
    for (int i = 0; i + 1 < N; ++i)
      for (int k = 0; k < 3; ++k) {  // v_{i+1,k} = J_a V_i + (J_b)_w w_{i+1} - target
        const ConstraintRow& row = rows[base + i * rows_per_joint + k];
        fiber.T.row(6 * (i + 1) + k) = row.J_a.transpose() * fiber.T.middleRows<6>(6 * i) +
                                       row.J_b.tail<3>().transpose() *
                                           fiber.T.middleRows<3>(6 * (i + 1) + 3);
        fiber.c[6 * (i + 1) + k] = row.J_a.dot(fiber.c.segment<6>(6 * i)) - row.target;
      }
    Eigen::MatrixXd& A = A_;
    A.setZero(n, n);
    fiber.RT.resize(6 * N, n);
    fiber.rhs_targets.setZero(n);
    for (int i = 0; i < N; ++i) {
      const auto Ti = fiber.T.middleRows<6>(6 * i);
      Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
      R.topLeftCorner<3, 3>() = M[first + i].A_inv.inverse();
      R.bottomRightCorner<3, 3>() = M[first + i].C_inv.inverse();
      fiber.RT.middleRows<6>(6 * i).noalias() = R * Ti;
      A.noalias() += Ti.transpose() * fiber.RT.middleRows<6>(6 * i);
    }
    // Implicit bending rows: lambda_b = (target - J_b V)/c_b, J_b touching w only.
    for (int i = 0; i + 1 < N; ++i)
      for (int k = 3; k < rows_per_joint; ++k) {
        const ConstraintRow& row = rows[base + i * rows_per_joint + k];
        const Eigen::RowVectorXd g = row.J_a.transpose() * fiber.T.middleRows<6>(6 * i) +
                                     row.J_b.transpose() * fiber.T.middleRows<6>(6 * (i + 1));
        const Eigen::RowVectorXd g_scaled = g / row.compliance;
        A.noalias() += g.transpose() * g_scaled;
        fiber.rhs_targets += g_scaled.transpose() * row.target;
      }
    fiber.A.compute(A);
    if (fiber.A.info() != Eigen::Success) return false;
    fiber.rhs = fiber.rhs_targets;
    for (int i = 0; i < N; ++i)
      fiber.rhs.noalias() +=
          fiber.RT.middleRows<6>(6 * i).transpose() * (V[first + i] - fiber.c.segment<6>(6 * i));
    fiber.q = fiber.A.solve(fiber.rhs);
    fiber.contact_rows.clear();
    counts_.dense_flops += N * (36.0 * n + 6.0 * n * n) + n * n * n / 6.0 + 2.0 * n * n;
  }

  // Contact rows in q: G_f = J_c T per fiber touching the row. A re-solve keeps them, less the
  // rows made dead since (the Coulomb law and the normal floor release rows as dead_row()).
  auto is_dead = [](const ConstraintRow& row) {
    return row.compliance == 1.0 && row.relative_compliance == 0.0 && row.J_a.isZero(0.0) &&
           row.J_b.isZero(0.0);
  };
  if (resolve) {
    for (Fiber& fiber : fibers_)
      for (std::size_t j = 0; j < fiber.contact_rows.size(); ++j) {
        const int k = fiber.contact_rows[j];
        if (dead_[k] || !is_dead(rows[contact_row_ids[k]])) continue;
        const auto pos = static_cast<Eigen::Index>(j);
        fiber.G.row(pos).setZero();
        fiber.W_f.row(pos).setZero();
        fiber.W_f.col(pos).setZero();
      }
    for (int k = 0; k < m; ++k) dead_[k] = is_dead(rows[contact_row_ids[k]]);
  } else {
  dead_.resize(m);
  for (int k = 0; k < m; ++k) dead_[k] = is_dead(rows[contact_row_ids[k]]);
  key_.resize(2 * static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    const ConstraintRow& row = rows[contact_row_ids[k]];
    const int fa = local_fiber_[row.seg_a / N], fb = local_fiber_[row.seg_b / N];
    fibers_[fa].contact_rows.push_back(k);
    if (fb != fa) fibers_[fb].contact_rows.push_back(k);
    key_[2 * k] = fa;
    key_[2 * k + 1] = fb;
  }
  for (Fiber& fiber : fibers_) {
    fiber.G.setZero(static_cast<Eigen::Index>(fiber.contact_rows.size()), n);
    fiber.contact_rows.clear();  // refilled in the same order below
  }
  for (int k = 0; k < m; ++k) {
    const ConstraintRow& row = rows[contact_row_ids[k]];
    for (int side = 0; side < 2; ++side) {
      const int seg = side == 0 ? row.seg_a : row.seg_b;
      Fiber& fiber = fibers_[local_fiber_[seg / N]];
      if (fiber.contact_rows.empty() || fiber.contact_rows.back() != k) fiber.contact_rows.push_back(k);
      const int i = seg - fiber.first_segment;
      const Vec6& J = side == 0 ? row.J_a : row.J_b;
      fiber.G.row(static_cast<Eigen::Index>(fiber.contact_rows.size()) - 1) +=
          J.transpose() * fiber.T.middleRows<6>(6 * i);
    }
  }
  }
  // Right-hand side target - J_c V_0, V_0 = T q_0 + c.
  rhs_.resize(m);
  for (int k = 0; k < m; ++k) rhs_[k] = rows[contact_row_ids[k]].target;
  for (Fiber& fiber : fibers_) {
    const Eigen::VectorXd Jc_V0 = fiber.G * fiber.q;
    for (std::size_t j = 0; j < fiber.contact_rows.size(); ++j)
      rhs_[fiber.contact_rows[j]] -= Jc_V0[static_cast<Eigen::Index>(j)];
  }
  for (int k = 0; k < m; ++k) {  // the drift part c of V at the contact
    const ConstraintRow& row = rows[contact_row_ids[k]];
    for (int side = 0; side < 2; ++side) {
      const int seg = side == 0 ? row.seg_a : row.seg_b;
      const Fiber& fiber = fibers_[local_fiber_[seg / N]];
      const Vec6& J = side == 0 ? row.J_a : row.J_b;
      rhs_[k] -= J.dot(fiber.c.segment<6>(6 * (seg - fiber.first_segment)));
    }
  }
  lap(clock, times_.assembly);

  if (m > 0) {
    ContactSpaceFactorization transient;
    ContactSpaceFactorization& kept = cache ? *cache : transient;
    Pattern& sym = resolve ? *last_pattern_ : pattern_for(kept, m);
    last_pattern_ = cache ? &sym : nullptr;
    lap(clock, times_.pattern);
    double* value = sym.W.valuePtr();
    std::fill(value, value + sym.W.nonZeros(), 0.0);
    std::size_t t = 0;
    // W_f = G A^-1 G^T = Z^T Z with Z = L^-1 G^T (A = L L^T): one triangular solve and the
    // lower half of a symmetric product.
    for (Fiber& fiber : fibers_) {
      const int mf = static_cast<int>(fiber.contact_rows.size());
      if (!resolve) {
        Z_ = fiber.G.transpose();
        fiber.A.matrixL().solveInPlace(Z_);
        fiber.W_f.setZero(mf, mf);
        fiber.W_f.selfadjointView<Eigen::Lower>().rankUpdate(Z_.transpose());
        counts_.dense_flops += 0.5 * mf * n * n + 0.5 * mf * mf * n;
      }
      for (int i = 0; i < mf; ++i)
        for (int j = 0; j <= i; ++j) value[sym.value_of_term[t++]] += fiber.W_f(i, j);
    }
    // Compliances as RowSystemSolver applies them: relative ones scale the row's diagonal of
    // J M J^T (not of W), so both solvers hold the same rows.
    for (int k = 0; k < m; ++k) {
      const ConstraintRow& row = rows[contact_row_ids[k]];
      double& d = value[sym.value_of_diagonal[k]];
      d += row.compliance;
      if (row.relative_compliance != 0.0)
        d += row.relative_compliance * (row.J_a.dot(apply_mobility(M[row.seg_a], row.J_a)) +
                                        row.J_b.dot(apply_mobility(M[row.seg_b], row.J_b)));
    }
    lap(clock, times_.assembly);
    bool solved = false;
    if (iterate_ && sym.factored && sym.iteration_budget >= RowSystemSolver::kMinIterationBudget) {
      solution_ = sym.last_solution.size() == m ? sym.last_solution : sym.ldlt.solve(rhs_);
      solved = refine(sym, kept);
      lap(clock, times_.iteration);
    }
    if (!solved) {
      sym.ldlt.factorize(sym.W);
      ++kept.factorizations;
      lap(clock, times_.factorization);
      sym.factored = sym.ldlt.info() == Eigen::Success;
      if (!sym.factored) return false;
      solution_ = sym.ldlt.solve(rhs_);
    }
    sym.last_solution = solution_;
    counts_.W_nonzeros = sym.W.nonZeros();
    const auto& L = sym.ldlt.matrixL().nestedExpression();
    counts_.L_nonzeros = L.nonZeros();
    for (int j = 0; j < m; ++j) {
      const double count = L.outerIndexPtr()[j + 1] - L.outerIndexPtr()[j];
      counts_.factor_flops += count * count;
    }
    if (sym.iteration_budget < 0) {  // RowSystemSolver::iteration_budget's rule
      const double iteration = 2.0 * static_cast<double>(L.nonZeros()) +
                               2.0 * static_cast<double>(sym.W.nonZeros()) + 5.0 * m;
      sym.iteration_budget = static_cast<int>(std::min<double>(
          RowSystemSolver::kMaxIterations, std::floor(0.5 * counts_.factor_flops / iteration)));
    }
    for (Fiber& fiber : fibers_) {  // q = A^-1 (rhs + G^T lambda)
      lambda_f_.resize(static_cast<Eigen::Index>(fiber.contact_rows.size()));
      for (std::size_t j = 0; j < fiber.contact_rows.size(); ++j)
        lambda_f_[static_cast<Eigen::Index>(j)] = solution_[fiber.contact_rows[j]];
      fiber.q = fiber.rhs;
      fiber.q.noalias() += fiber.G.transpose() * lambda_f_;
      fiber.A.solveInPlace(fiber.q);
    }
    for (int k = 0; k < m; ++k) lambda[contact_row_ids[k]] = solution_[k];
  }

  // Velocities; joint forces X_i from each segment's force balance, X_i = X_{i-1} + F_i with
  // F_i = R_i (V_i - V_free,i) less the contact and bending loads on i (+X_i acts on i, -X_i on
  // i+1); bending multipliers from their rows.
  std::vector<Vec6> load(static_cast<std::size_t>(nf) * N, Vec6::Zero());
  for (int k = 0; k < m; ++k) {
    const ConstraintRow& row = rows[contact_row_ids[k]];
    load[local_fiber_[row.seg_a / N] * N + row.seg_a % N] += solution_[k] * row.J_a;
    load[local_fiber_[row.seg_b / N] * N + row.seg_b % N] += solution_[k] * row.J_b;
  }
  for (int lf = 0; lf < nf; ++lf) {
    Fiber& fiber = fibers_[lf];
    const int first = fiber.first_segment, base = fibers[lf] * rows_per_fiber;
    const Eigen::VectorXd Vf = fiber.T * fiber.q + fiber.c;
    for (int i = 0; i < N; ++i) V[first + i] = Vf.segment<6>(6 * i);
    for (int i = 0; i + 1 < N; ++i)
      for (int k = 3; k < rows_per_joint; ++k) {
        const int r = base + i * rows_per_joint + k;
        const ConstraintRow& row = rows[r];
        lambda[r] = (row.target - row.J_a.dot(V[first + i]) - row.J_b.dot(V[first + i + 1])) /
                    row.compliance;
        load[lf * N + i] += lambda[r] * row.J_a;
        load[lf * N + i + 1] += lambda[r] * row.J_b;
      }
    Vec3 X = Vec3::Zero();
    for (int i = 0; i + 1 < N; ++i) {
      const Vec6 dV = V[first + i] - V_free[lf * N + i];
      X += M[first + i].A_inv.inverse() * dV.head<3>() - load[lf * N + i].head<3>();
      for (int k = 0; k < 3; ++k) lambda[base + i * rows_per_joint + k] = X[k];
    }
    local_fiber_[fibers[lf]] = -1;
  }
  lap(clock, times_.iteration);
  return true;
}

}  // namespace flocsim
