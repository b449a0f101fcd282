#include "dynamics/solver.h"

#include <algorithm>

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

bool RowSystemSolver::solve(const std::vector<ConstraintRow>& rows,
                            const std::vector<int>& row_ids,
                            const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
                            std::vector<double>& lambda, int band_width) {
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
    fill_sparse(rows, row_ids, sparse_);
    Eigen::Map<Eigen::VectorXd> b(rhs_.data(), n);
    Eigen::VectorXd x;
    if (n < kAmdFromRows) {
      ldlt_natural_.compute(sparse_);
      ok = ldlt_natural_.info() == Eigen::Success;
      if (ok) x = ldlt_natural_.solve(b);
    } else {
      ldlt_amd_.compute(sparse_);
      ok = ldlt_amd_.info() == Eigen::Success;
      if (ok) x = ldlt_amd_.solve(b);
    }
    if (ok) b = x;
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
