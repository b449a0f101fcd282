#include "dynamics/solver.h"

#include <algorithm>
#include <cmath>

namespace flocsim {

void RowSystemSolver::build_incidence(const std::vector<ConstraintRow>& rows,
                                      const std::vector<int>& row_ids, int segment_count) {
  if (static_cast<int>(local_of_segment_.size()) < segment_count)
    local_of_segment_.resize(segment_count, -1);
  touched_segments_.clear();
  for (auto& list : incidence_) list.clear();
  const int n = static_cast<int>(row_ids.size());
  for (int k = 0; k < n; ++k) {
    const ConstraintRow& row = rows[row_ids[k]];
    for (int slot = 0; slot < 2; ++slot) {
      const int seg = slot == 0 ? row.seg_a : row.seg_b;
      int& local = local_of_segment_[seg];
      if (local < 0) {
        local = static_cast<int>(touched_segments_.size());
        touched_segments_.push_back(seg);
        if (static_cast<int>(incidence_.size()) <= local) incidence_.emplace_back();
      }
      incidence_[local].push_back(2 * k + slot);
    }
  }
}

void RowSystemSolver::prepare(const std::vector<ConstraintRow>& rows,
                              const std::vector<int>& row_ids,
                              const std::vector<SegmentMobility>& M, const std::vector<Vec6>& V) {
  const int n = static_cast<int>(row_ids.size());
  build_incidence(rows, row_ids, static_cast<int>(M.size()));
  // M J^T per row and slot, and the right-hand side target - J V_free.
  MJ_.resize(2 * n);
  rhs_.resize(n);
  for (int k = 0; k < n; ++k) {
    const ConstraintRow& row = rows[row_ids[k]];
    MJ_[2 * k] = apply_mobility(M[row.seg_a], row.J_a);
    MJ_[2 * k + 1] = apply_mobility(M[row.seg_b], row.J_b);
    rhs_[k] = row.target - row.J_a.dot(V[row.seg_a]) - row.J_b.dot(V[row.seg_b]);
  }
}

void RowSystemSolver::release() {
  for (int seg : touched_segments_) local_of_segment_[seg] = -1;
}

// (J M J^T)_rs = sum over segments shared by rows r and s of J_r . M J_s^T (lower triangle),
// diagonal scaled by (1 + relative compliance) plus the absolute compliance.
void RowSystemSolver::fill_sparse(const std::vector<ConstraintRow>& rows,
                                  const std::vector<int>& row_ids, Eigen::SparseMatrix<double>& A) {
  const int n = static_cast<int>(row_ids.size());
  auto J_of = [&](int entry) -> const Vec6& {
    const ConstraintRow& row = rows[row_ids[entry / 2]];
    return entry % 2 == 0 ? row.J_a : row.J_b;
  };
  triplets_.clear();
  for (int k = 0; k < n; ++k)
    if (rows[row_ids[k]].compliance != 0.0) triplets_.emplace_back(k, k, rows[row_ids[k]].compliance);
  for (const auto& list : incidence_)
    for (int e : list)
      for (int f : list)
        if (e / 2 >= f / 2) {
          const double scale = e == f ? 1.0 + rows[row_ids[e / 2]].relative_compliance : 1.0;
          triplets_.emplace_back(e / 2, f / 2, scale * J_of(e).dot(MJ_[f]));
        }
  A.resize(n, n);
  A.setFromTriplets(triplets_.begin(), triplets_.end());
}

void RowSystemSolver::assemble(const std::vector<ConstraintRow>& rows,
                               const std::vector<int>& row_ids,
                               const std::vector<SegmentMobility>& M, const std::vector<Vec6>& V,
                               Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b) {
  prepare(rows, row_ids, M, V);
  fill_sparse(rows, row_ids, A);
  b = Eigen::Map<const Eigen::VectorXd>(rhs_.data(), static_cast<Eigen::Index>(rhs_.size()));
  release();
}

// Multiply-adds of a numeric factorisation (sum of the squared column counts of L) over those
// of one conjugate-gradient iteration (two triangular solves, the product with A, the vector
// updates): what iterating may spend on a solve before a refactorisation would have been
// cheaper, halved so that a solve that fails to converge costs at most half a factorisation.
// The pattern alone fixes it, so the choice is the same in every run.
int RowSystemSolver::iteration_budget(const Pattern& sym, int n) {
  const auto& L = sym.ldlt.matrixL().nestedExpression();
  double factor = 0.0;
  for (int j = 0; j < n; ++j) {
    const double c = L.outerIndexPtr()[j + 1] - L.outerIndexPtr()[j];
    factor += c * c;
  }
  const double iteration = 2.0 * static_cast<double>(L.nonZeros()) +
                           2.0 * static_cast<double>(sym.A.nonZeros()) + 5.0 * n;
  return static_cast<int>(std::min<double>(kMaxIterations, std::floor(0.5 * factor / iteration)));
}

void ClusterFactorization::start_epoch() {
  std::erase_if(patterns, [](const std::unique_ptr<Pattern>& p) { return !p->used; });
  for (auto& p : patterns) {
    p->factored = false;
    p->last_solution.resize(0);
    p->used = false;
  }
}

RowSystemSolver::Pattern& RowSystemSolver::pattern_for(ClusterFactorization& cache,
                                                       const std::vector<ConstraintRow>& rows,
                                                       const std::vector<int>& row_ids) {
  const int n = static_cast<int>(row_ids.size());
  key_.clear();
  for (int id : row_ids) key_.emplace_back(rows[id].seg_a, rows[id].seg_b);
  for (auto& entry : cache.patterns)
    if (entry->key == key_) {
      entry->used = true;
      return *entry;
    }

  auto entry = std::make_unique<Pattern>();
  Pattern& sym = *entry;
  sym.key = key_;
  // The products of the incidence sweep (the same sweep fills the values on every solve).
  std::vector<std::pair<int, int>> terms;
  for (const auto& list : incidence_)
    for (int e : list)
      for (int f : list)
        if (e / 2 >= f / 2) terms.emplace_back(e / 2, f / 2);

  sym.new_of_row.resize(n);
  if (n < kAmdFromRows) {
    for (int k = 0; k < n; ++k) sym.new_of_row[k] = k;
  } else {
    triplets_.clear();
    for (const auto& [r, c] : terms) {
      triplets_.emplace_back(r, c, 1.0);
      triplets_.emplace_back(c, r, 1.0);
    }
    Eigen::SparseMatrix<double> pattern(n, n);
    pattern.setFromTriplets(triplets_.begin(), triplets_.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
    Eigen::AMDOrdering<int>()(pattern, inverse);  // the ordering comes as its inverse
    const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order = inverse.inverse();
    for (int k = 0; k < n; ++k) sym.new_of_row[k] = order.indices()[k];
  }

  // Upper triangle of the permuted matrix: entry (min, max) of the new positions.
  triplets_.clear();
  for (const auto& [r, c] : terms) {
    const int i = sym.new_of_row[r], j = sym.new_of_row[c];
    triplets_.emplace_back(std::min(i, j), std::max(i, j), 0.0);
  }
  sym.A.resize(n, n);
  sym.A.setFromTriplets(triplets_.begin(), triplets_.end());
  sym.A.makeCompressed();
  auto slot = [&](int i, int j) {
    const int row = std::min(i, j), col = std::max(i, j);
    const int* begin = sym.A.innerIndexPtr() + sym.A.outerIndexPtr()[col];
    const int* end = sym.A.innerIndexPtr() + sym.A.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(begin, end, row) - sym.A.innerIndexPtr());
  };
  sym.value_of_term.resize(terms.size());
  for (std::size_t t = 0; t < terms.size(); ++t)
    sym.value_of_term[t] = slot(sym.new_of_row[terms[t].first], sym.new_of_row[terms[t].second]);
  sym.value_of_diagonal.resize(n);
  for (int k = 0; k < n; ++k) sym.value_of_diagonal[k] = slot(sym.new_of_row[k], sym.new_of_row[k]);
  sym.ldlt.analyzePattern(sym.A);
  cache.patterns.push_back(std::move(entry));
  return sym;
}

// (J M J^T)_rs = sum over segments shared by rows r and s of J_r . M J_s^T, assembled straight
// into the cached permuted pattern; diagonal scaled by (1 + relative compliance) plus the
// absolute compliance.
bool RowSystemSolver::solve_sparse(const std::vector<ConstraintRow>& rows,
                                   const std::vector<int>& row_ids, ClusterFactorization& cache) {
  const int n = static_cast<int>(row_ids.size());
  Pattern& sym = pattern_for(cache, rows, row_ids);
  double* value = sym.A.valuePtr();
  std::fill(value, value + sym.A.nonZeros(), 0.0);
  auto J_of = [&](int entry) -> const Vec6& {
    const ConstraintRow& row = rows[row_ids[entry / 2]];
    return entry % 2 == 0 ? row.J_a : row.J_b;
  };
  std::size_t t = 0;
  for (const auto& list : incidence_)
    for (int e : list)
      for (int f : list)
        if (e / 2 >= f / 2) value[sym.value_of_term[t++]] += J_of(e).dot(MJ_[f]);
  for (int k = 0; k < n; ++k) {
    const ConstraintRow& row = rows[row_ids[k]];
    double& d = value[sym.value_of_diagonal[k]];
    d = d * (1.0 + row.relative_compliance) + row.compliance;
  }
  permuted_rhs_.resize(n);
  for (int k = 0; k < n; ++k) permuted_rhs_[sym.new_of_row[k]] = rhs_[k];

  bool solved = false;
  if (iterate_ && sym.factored && sym.iteration_budget >= kMinIterationBudget) {
    if (sym.last_solution.size() == n)
      solution_ = sym.last_solution;
    else
      solution_ = sym.ldlt.solve(permuted_rhs_);
    solved = refine(sym, cache);
  }
  if (!solved) {
    sym.ldlt.factorize(sym.A);
    ++cache.factorizations;
    sym.factored = sym.ldlt.info() == Eigen::Success;
    if (!sym.factored) return false;
    if (sym.iteration_budget < 0) sym.iteration_budget = iteration_budget(sym, n);
    solution_ = sym.ldlt.solve(permuted_rhs_);
  }
  sym.last_solution = solution_;
  for (int k = 0; k < n; ++k) rhs_[k] = solution_[sym.new_of_row[k]];
  return true;
}

bool RowSystemSolver::refine(Pattern& sym, ClusterFactorization& cache) {
  const double b_norm = permuted_rhs_.norm();
  if (b_norm == 0.0) {
    solution_.setZero();
    return true;
  }
  const auto A = sym.A.selfadjointView<Eigen::Upper>();
  const double tolerance = kRelativeResidual * b_norm;
  residual_ = permuted_rhs_ - A * solution_;
  preconditioned_ = sym.ldlt.solve(residual_);
  direction_ = preconditioned_;
  double rz = residual_.dot(preconditioned_);
  for (int it = 0;; ++it) {
    if (residual_.norm() <= tolerance) return true;
    if (it == sym.iteration_budget) return false;
    ++cache.cg_iterations;
    A_direction_ = A * direction_;
    const double curvature = direction_.dot(A_direction_);
    if (!(curvature > 0.0) || !(rz > 0.0)) return false;  // breakdown: refactorise
    const double alpha = rz / curvature;
    solution_ += alpha * direction_;
    residual_ -= alpha * A_direction_;
    preconditioned_ = sym.ldlt.solve(residual_);
    const double rz_next = residual_.dot(preconditioned_);
    direction_ = preconditioned_ + (rz_next / rz) * direction_;
    rz = rz_next;
  }
}

bool RowSystemSolver::solve(const std::vector<ConstraintRow>& rows,
                            const std::vector<int>& row_ids,
                            const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
                            std::vector<double>& lambda, int band_width,
                            ClusterFactorization* cache) {
  const int n = static_cast<int>(row_ids.size());
  if (n == 0) return true;
  prepare(rows, row_ids, M, V);

  bool ok = true;
  if (band_width >= 0) {
    auto J_of = [&](int entry) -> const Vec6& {
      const ConstraintRow& row = rows[row_ids[entry / 2]];
      return entry % 2 == 0 ? row.J_a : row.J_b;
    };
    band_.reset(n, band_width);
    for (const auto& list : incidence_)
      for (int e : list)
        for (int f : list)
          if (e / 2 >= f / 2) band_.at(e / 2, f / 2) += J_of(e).dot(MJ_[f]);
    for (int k = 0; k < n; ++k) {
      const ConstraintRow& row = rows[row_ids[k]];
      band_.at(k, k) = band_.at(k, k) * (1.0 + row.relative_compliance) + row.compliance;
    }
    ok = band_.factorize();
    if (ok) band_.solve(rhs_.data());
  } else {
    if (cache) {
      ok = solve_sparse(rows, row_ids, *cache);
    } else {
      ClusterFactorization transient;
      ok = solve_sparse(rows, row_ids, transient);
    }
  }

  release();
  if (!ok) return false;
  for (int k = 0; k < n; ++k) {
    const ConstraintRow& row = rows[row_ids[k]];
    lambda[row_ids[k]] = rhs_[k];
    V[row.seg_a] += rhs_[k] * MJ_[2 * k];
    V[row.seg_b] += rhs_[k] * MJ_[2 * k + 1];
  }
  return true;
}

}  // namespace flocsim
