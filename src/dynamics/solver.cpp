#include "dynamics/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace flocsim {

namespace {
using Clock = std::chrono::steady_clock;
// Adds the time since t to `total` and restarts t.
void lap(Clock::time_point& t, double& total) {
  const auto now = Clock::now();
  total += std::chrono::duration<double>(now - t).count();
  t = now;
}

// Sum over an index range of value[p] x[index[p]] in four partial sums. A sparse triangular
// sweep done as one running sum per row or column is a dependent chain of floating-point adds
// (latency-bound, one entry per add latency); four chains run side by side.
double sparse_dot(const double* value, const int* index, int begin, int end, const double* x) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int p = begin;
  for (; p + 4 <= end; p += 4) {
    s0 += value[p] * x[index[p]];
    s1 += value[p + 1] * x[index[p + 1]];
    s2 += value[p + 2] * x[index[p + 2]];
    s3 += value[p + 3] * x[index[p + 3]];
  }
  for (; p < end; ++p) s0 += value[p] * x[index[p]];
  return (s0 + s1) + (s2 + s3);
}
}  // namespace

// Eigen's conversion of L to row storage counted and allocated anew on every factorisation (2-3 %
// of a floc step). L's structure follows from the pattern's, so the rows (each in increasing
// column order, as that conversion left them) and the place of every entry in them are found
// once, and a later factor of the same pattern only moves its values there.
void KeptPatternLDLT::analyzePattern(const Eigen::SparseMatrix<double>& a) {
  Base::analyzePattern(a);
  row_start_.clear();
  row_pattern_.clear();
}

// Eigen 3.4's SimplicialCholeskyBase::factorize_preordered<true> with natural order (no
// permutation: Eigen uses the given upper triangle as it is), the row patterns taken from the
// first factorisation's climb.
void KeptPatternLDLT::factorize(const Eigen::SparseMatrix<double>& ap) {
  const int size = static_cast<int>(ap.rows());
  const int* column_start = ap.outerIndexPtr();
  const int* row_of = ap.innerIndexPtr();
  const double* value = ap.valuePtr();
  if (row_start_.empty()) {
    // Row k of L: every node reached in the elimination tree from an entry A(i, k), i < k, in
    // Eigen's order (paths in the order of the column's entries, each path's nodes stacked in
    // reverse at the top of one array).
    row_start_.assign(size + 1, 0);
    std::vector<int> stack(size), tags(size);
    for (int k = 0; k < size; ++k) {
      int top = size;
      tags[k] = k;
      for (int q = column_start[k]; q < column_start[k + 1]; ++q) {
        int i = row_of[q];
        if (i > k) continue;
        int len = 0;
        for (; tags[i] != k; i = m_parent[i]) {
          stack[len++] = i;
          tags[i] = k;
        }
        while (len > 0) stack[--top] = stack[--len];
      }
      row_pattern_.insert(row_pattern_.end(), stack.begin() + top, stack.end());
      row_start_[k + 1] = static_cast<int>(row_pattern_.size());
    }
  }
  const int* Lp = m_matrix.outerIndexPtr();
  int* Li = m_matrix.innerIndexPtr();
  double* Lx = m_matrix.valuePtr();
  y_.assign(size, 0.0);
  m_diag.resize(size);
  bool ok = true;
  for (int k = 0; k < size; ++k) {
    y_[k] = 0.0;
    m_nonZerosPerCol[k] = 0;
    for (int q = column_start[k]; q < column_start[k + 1]; ++q)
      if (row_of[q] <= k) y_[row_of[q]] += value[q];  // scatter A(i, k) (sum duplicates)
    double d = y_[k] * m_shiftScale + m_shiftOffset;
    y_[k] = 0.0;
    for (int t = row_start_[k]; t < row_start_[k + 1]; ++t) {
      const int i = row_pattern_[t];
      const double yi = y_[i];
      y_[i] = 0.0;
      const double l_ki = yi / m_diag[i];
      const int p2 = Lp[i] + m_nonZerosPerCol[i];
      int p = Lp[i];
      for (; p < p2; ++p) y_[Li[p]] -= Lx[p] * yi;
      d -= l_ki * yi;
      Li[p] = k;
      Lx[p] = l_ki;
      ++m_nonZerosPerCol[i];
    }
    m_diag[k] = d;
    if (d == 0.0) {
      ok = false;
      break;
    }
  }
  m_info = ok ? Eigen::Success : Eigen::NumericalIssue;
  m_factorizationIsOk = true;
}

void ClusterFactorization::Pattern::keep_rows_of_factor() {
  const auto& L = ldlt.matrixL().nestedExpression();
  const int n = static_cast<int>(L.cols());
  const int nnz = static_cast<int>(L.nonZeros());
  const int* column_start = L.outerIndexPtr();
  const int* row_of = L.innerIndexPtr();
  if (static_cast<int>(by_row_of_entry.size()) != nnz || L_by_row.rows() != n) {
    std::vector<int> row_start(n + 1, 0);
    for (int p = 0; p < nnz; ++p) ++row_start[row_of[p] + 1];
    for (int i = 0; i < n; ++i) row_start[i + 1] += row_start[i];
    L_by_row.resize(n, n);
    L_by_row.resizeNonZeros(nnz);
    std::copy(row_start.begin(), row_start.end(), L_by_row.outerIndexPtr());
    by_row_of_entry.resize(nnz);
    for (int j = 0; j < n; ++j)
      for (int p = column_start[j]; p < column_start[j + 1]; ++p) {
        const int q = row_start[row_of[p]]++;
        L_by_row.innerIndexPtr()[q] = j;
        by_row_of_entry[p] = q;
      }
  }
  const double* value = L.valuePtr();
  double* by_row = L_by_row.valuePtr();
  for (int p = 0; p < nnz; ++p) by_row[by_row_of_entry[p]] = value[p];
}

// x <- (L D L^T)^-1 x (natural order: no permutation). The sweeps are Eigen's solve done as
// gathers instead of its scatter in the forward sweep: in a floc the columns of L come in dense
// fiber cliques, so the scatter updates the same entries from column after column, each update
// waiting for the store of the one before. Both sweeps are dot products here, by rows of L
// (L_by_row) forward and by its columns backward. The sums are ordered differently from Eigen's,
// so the result differs at round-off; it depends only on the factor, never on the thread.
void ClusterFactorization::Pattern::solve_in_place(Eigen::VectorXd& x) const {
  const auto& L = ldlt.matrixL().nestedExpression();
  const auto& D = ldlt.vectorD();
  const int n = static_cast<int>(x.size());
  double* xv = x.data();
  const int* row_start = L_by_row.outerIndexPtr();
  for (int i = 0; i < n; ++i)  // L y = x
    xv[i] -= sparse_dot(L_by_row.valuePtr(), L_by_row.innerIndexPtr(), row_start[i],
                        row_start[i + 1], xv);
  for (int j = 0; j < n; ++j) xv[j] /= D[j];
  const int* col_start = L.outerIndexPtr();
  for (int j = n - 1; j >= 0; --j)  // L^T x = y
    xv[j] -= sparse_dot(L.valuePtr(), L.innerIndexPtr(), col_start[j], col_start[j + 1], xv);
}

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

// Multiply-adds of a numeric factorisation of the pattern: the sum of the squared column counts
// of L.
double RowSystemSolver::factorization_multiply_adds(const Pattern& sym) {
  const auto& L = sym.ldlt.matrixL().nestedExpression();
  double total = 0.0;
  for (Eigen::Index j = 0; j < L.outerSize(); ++j) {
    const double c = L.outerIndexPtr()[j + 1] - L.outerIndexPtr()[j];
    total += c * c;
  }
  return total;
}

// Multiply-adds of a numeric factorisation (sum of the squared column counts of L) over those
// of one conjugate-gradient iteration (two triangular solves, the product with A, the vector
// updates): what iterating may spend on a solve before a refactorisation would have been
// cheaper, halved so that a solve that fails to converge costs at most half a factorisation.
// The pattern alone fixes it, so the choice is the same in every run.
int RowSystemSolver::iteration_budget(const Pattern& sym, int n) {
  const auto& L = sym.ldlt.matrixL().nestedExpression();
  const double factor = factorization_multiply_adds(sym);
  const double iteration = 2.0 * static_cast<double>(L.nonZeros()) +
                           2.0 * static_cast<double>(sym.A.nonZeros()) + 5.0 * n;
  return static_cast<int>(std::min<double>(kMaxIterations, std::floor(0.5 * factor / iteration)));
}

void ClusterFactorization::start_epoch() {
  std::erase_if(patterns, [](const std::unique_ptr<Pattern>& p) { return !p->used; });
  for (auto& p : patterns) {
    p->factored_in_an_earlier_epoch = p->factored_in_an_earlier_epoch || p->factored;
    p->factored = false;
    p->last_solution.resize(0);
    p->earlier_solution.resize(0);
    p->used = false;
  }
}

// Consecutive rows that couple the same segment pair (a joint's rows, a contact's normal and
// friction rows) have the same neighbours in J M J^T, so AMD can order a graph of these groups
// instead of the rows, and each group's rows stay together. AMD counts degrees in nodes, so a
// group is given one node per kRowsPerNode of its rows (a ball joint with implicit torques: 2; a
// stuck contact: 1): with one node per group the 540-fiber Fig. 3(a) cluster at strain 30 took
// 40 % more multiply-adds to factorise than the row ordering, with these weights about as many.
// Groups are adjacent when they share a segment.
void RowSystemSolver::order_by_groups(std::vector<int>& new_of_row) {
  const int n = static_cast<int>(key_.size());
  group_of_row_.resize(n);
  group_first_row_.clear();
  for (int k = 0; k < n; ++k) {
    if (k == 0 || key_[k] != key_[k - 1]) group_first_row_.push_back(k);
    group_of_row_[k] = static_cast<int>(group_first_row_.size()) - 1;
  }
  const int groups = static_cast<int>(group_first_row_.size());
  group_first_row_.push_back(n);
  group_first_node_.resize(groups + 1);
  group_first_node_[0] = 0;
  for (int g = 0; g < groups; ++g) {
    const int rows_in_group = group_first_row_[g + 1] - group_first_row_[g];
    group_first_node_[g + 1] = group_first_node_[g] + std::max(1, rows_in_group / kRowsPerNode);
  }
  const int nodes = group_first_node_[groups];

  triplets_.clear();
  auto connect = [&](int a, int b) {  // every node of group a with every node of group b
    for (int i = group_first_node_[a]; i < group_first_node_[a + 1]; ++i)
      for (int j = group_first_node_[b]; j < group_first_node_[b + 1]; ++j) {
        triplets_.emplace_back(i, j, 1.0);
        if (i != j) triplets_.emplace_back(j, i, 1.0);
      }
  };
  for (int g = 0; g < groups; ++g) connect(g, g);  // AMD needs the diagonal
  std::vector<int>& touching = group_scratch_;
  for (const auto& list : incidence_) {
    touching.clear();
    for (int e : list)  // entries in row order: a group's rows are consecutive
      if (touching.empty() || touching.back() != group_of_row_[e / 2])
        touching.push_back(group_of_row_[e / 2]);
    for (std::size_t a = 0; a < touching.size(); ++a)
      for (std::size_t b = 0; b < a; ++b) connect(touching[a], touching[b]);
  }
  Eigen::SparseMatrix<double> graph(nodes, nodes);
  graph.setFromTriplets(triplets_.begin(), triplets_.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
  Eigen::AMDOrdering<int>()(graph, inverse);  // inverse.indices()[p]: the node at position p
  // A group goes where its first-ordered node goes.
  node_group_.resize(nodes);
  for (int g = 0; g < groups; ++g)
    for (int i = group_first_node_[g]; i < group_first_node_[g + 1]; ++i) node_group_[i] = g;
  group_placed_.assign(groups, 0);
  int position = 0;
  for (int p = 0; p < nodes; ++p) {
    const int g = node_group_[inverse.indices()[p]];
    if (group_placed_[g]) continue;
    group_placed_[g] = 1;
    for (int k = group_first_row_[g]; k < group_first_row_[g + 1]; ++k) new_of_row[k] = position++;
  }
}

RowSystemSolver::Pattern& RowSystemSolver::pattern_for(ClusterFactorization& cache,
                                                       const std::vector<ConstraintRow>& rows,
                                                       const std::vector<int>& row_ids) {
  const int n = static_cast<int>(row_ids.size());
  key_.clear();
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a over the segment pairs
  for (int id : row_ids) {
    key_.emplace_back(rows[id].seg_a, rows[id].seg_b);
    for (int seg : {rows[id].seg_a, rows[id].seg_b})
      hash = (hash ^ static_cast<std::uint32_t>(seg)) * 1099511628211ull;
  }
  // A floc's patterns share their long joint part: the hash spares comparing it.
  for (auto& entry : cache.patterns)
    if (entry->key_hash == hash && entry->key == key_) {
      entry->used = true;
      return *entry;
    }

  auto entry = std::make_unique<Pattern>();
  Pattern& sym = *entry;
  sym.key = key_;
  sym.key_hash = hash;
  sym.new_of_row.resize(n);
  if (n < kAmdFromRows) {
    for (int k = 0; k < n; ++k) sym.new_of_row[k] = k;
  } else {
    order_by_groups(sym.new_of_row);
  }

  // The products of the incidence sweep (the same sweep fills the values on every solve) land
  // on entry (min, max) of the new positions: the upper triangle of the permuted matrix.
  term_row_.clear();
  term_col_.clear();
  for (const auto& list : incidence_)
    for (int e : list)
      for (int f : list)
        if (e / 2 >= f / 2) {
          const int i = sym.new_of_row[e / 2], j = sym.new_of_row[f / 2];
          term_row_.push_back(std::min(i, j));
          term_col_.push_back(std::max(i, j));
        }
  // Compressed columns by two stable counting sorts (by row, then by column): rows ascend in
  // each column, and repeated entries are adjacent and share a value slot.
  const int terms = static_cast<int>(term_row_.size());
  auto sort_by = [&](const std::vector<int>& key, const std::vector<int>& in, std::vector<int>& out) {
    bucket_.assign(n + 1, 0);
    for (int t : in) ++bucket_[key[t] + 1];
    for (int k = 0; k < n; ++k) bucket_[k + 1] += bucket_[k];
    out.resize(in.size());
    for (int t : in) out[bucket_[key[t]]++] = t;
  };
  term_order_.resize(terms);
  for (int t = 0; t < terms; ++t) term_order_[t] = t;
  sort_by(term_row_, term_order_, term_scratch_);
  sort_by(term_col_, term_scratch_, term_order_);
  outer_.assign(n + 1, 0);
  inner_.clear();
  sym.value_of_term.resize(terms);
  for (int u = 0; u < terms; ++u) {
    const int t = term_order_[u];
    const bool repeat = u > 0 && term_row_[t] == term_row_[term_order_[u - 1]] &&
                        term_col_[t] == term_col_[term_order_[u - 1]];
    if (!repeat) {
      inner_.push_back(term_row_[t]);
      ++outer_[term_col_[t] + 1];
    }
    sym.value_of_term[t] = static_cast<int>(inner_.size()) - 1;
  }
  for (int k = 0; k < n; ++k) outer_[k + 1] += outer_[k];
  sym.A.resize(n, n);  // compressed and empty
  sym.A.resizeNonZeros(static_cast<Eigen::Index>(inner_.size()));
  std::copy(outer_.begin(), outer_.end(), sym.A.outerIndexPtr());
  std::copy(inner_.begin(), inner_.end(), sym.A.innerIndexPtr());
  std::fill(sym.A.valuePtr(), sym.A.valuePtr() + inner_.size(), 0.0);
  // Every row meets itself in the sweep, and its diagonal ends its column.
  sym.value_of_diagonal.resize(n);
  for (int k = 0; k < n; ++k) sym.value_of_diagonal[k] = outer_[sym.new_of_row[k] + 1] - 1;
  sym.ldlt.analyzePattern(sym.A);
  cache.patterns.push_back(std::move(entry));
  return sym;
}

// (J M J^T)_rs = sum over segments shared by rows r and s of J_r . M J_s^T, assembled straight
// into the cached permuted pattern; diagonal scaled by (1 + relative compliance) plus the
// absolute compliance.
// A dead row has J = 0, so an assembly gives its entries sums of products with a zero factor:
// zero (up to the sign of zero, which no later sum or product of the solve can show), and its
// diagonal 0 (1 + 0) + 1 = 1 exactly.
void RowSystemSolver::zero_released_rows(Pattern& sym, const std::vector<ConstraintRow>& rows,
                                         const std::vector<int>& row_ids) {
  const int n = static_cast<int>(row_ids.size());
  const int* column_start = sym.A.outerIndexPtr();
  const int* row_of = sym.A.innerIndexPtr();
  if (sym.upper_row_start.empty()) {  // the upper triangle's slots by row, once per pattern
    sym.upper_row_start.assign(n + 1, 0);
    for (int q = 0; q < column_start[n]; ++q) ++sym.upper_row_start[row_of[q] + 1];
    for (int i = 0; i < n; ++i) sym.upper_row_start[i + 1] += sym.upper_row_start[i];
    sym.upper_row_slot.resize(column_start[n]);
    std::vector<int> next(sym.upper_row_start.begin(), sym.upper_row_start.end() - 1);
    for (int j = 0; j < n; ++j)
      for (int q = column_start[j]; q < column_start[j + 1]; ++q)
        sym.upper_row_slot[next[row_of[q]]++] = q;
  }
  double* value = sym.A.valuePtr();
  for (int k = 0; k < n; ++k) {
    const int p = sym.new_of_row[k];
    if (!sym.assembled_live[p] || !is_dead(rows[row_ids[k]])) continue;
    for (int q = column_start[p]; q < column_start[p + 1]; ++q) value[q] = 0.0;
    for (int q = sym.upper_row_start[p]; q < sym.upper_row_start[p + 1]; ++q)
      value[sym.upper_row_slot[q]] = 0.0;
    value[column_start[p + 1] - 1] = 1.0;  // the diagonal ends its column
    sym.assembled_live[p] = 0;
  }
}

bool RowSystemSolver::solve_sparse(const std::vector<ConstraintRow>& rows,
                                   const std::vector<int>& row_ids, ClusterFactorization& cache,
                                   bool rows_only_released) {
  const int n = static_cast<int>(row_ids.size());
  auto clock = Clock::now();
  Pattern& sym = pattern_for(cache, rows, row_ids);
  lap(clock, times_.pattern);
  if (rows_only_released && sym.assembled_evaluation == cache.last_evaluation) {
    zero_released_rows(sym, rows, row_ids);
  } else {
    double* value = sym.A.valuePtr();
    std::fill(value, value + sym.A.nonZeros(), 0.0);
    auto J_of = [&](int entry) -> const Vec6& {
      const ConstraintRow& row = rows[row_ids[entry / 2]];
      return entry % 2 == 0 ? row.J_a : row.J_b;
    };
    std::size_t t = 0;
    // A segment's entries are in row order (build_incidence), so the partners f of e in the
    // lower triangle (row of f <= row of e) come first and the sweep stops at the first beyond.
    for (const auto& list : incidence_)
      for (int e : list) {
        const Vec6& J_e = J_of(e);
        for (int f : list) {
          if (f / 2 > e / 2) break;
          value[sym.value_of_term[t++]] += J_e.dot(MJ_[f]);
        }
      }
    sym.assembled_live.resize(n);
    for (int k = 0; k < n; ++k) {
      const ConstraintRow& row = rows[row_ids[k]];
      double& d = value[sym.value_of_diagonal[k]];
      d = d * (1.0 + row.relative_compliance) + row.compliance;
      sym.assembled_live[sym.new_of_row[k]] = !is_dead(row);
    }
    sym.assembled_evaluation = cache.last_evaluation;
  }
  permuted_rhs_.resize(n);
  for (int k = 0; k < n; ++k) permuted_rhs_[sym.new_of_row[k]] = rhs_[k];
  lap(clock, times_.assembly);

  bool solved = solve_released(sym, rows, row_ids, cache);
  if (solved) lap(clock, times_.iteration);
  if (!solved && iterate_ && sym.factored && sym.iteration_budget >= kMinIterationBudget) {
    if (sym.last_solution.size() == n && sym.earlier_solution.size() == n &&
        sym.last_solution_evaluation == cache.last_evaluation - 1 &&
        sym.earlier_solution_evaluation == cache.last_evaluation - 2) {
      solution_ = 2.0 * sym.last_solution - sym.earlier_solution;  // linear extrapolation
    } else if (sym.last_solution.size() == n) {
      solution_ = sym.last_solution;
    } else {
      solution_ = permuted_rhs_;
      sym.solve_in_place(solution_);
    }
    solved = refine(sym, cache);
    lap(clock, times_.iteration);
  }
  if (!solved) {
    if (sym.factored)
      ++cache.factorizations_stale;
    else if (sym.factored_in_an_earlier_epoch)
      ++cache.factorizations_new_epoch;
    else
      ++cache.factorizations_new_pattern;
    sym.ldlt.factorize(sym.A);
    ++cache.factorizations;
    lap(clock, times_.factorization);
    sym.factored = sym.ldlt.info() == Eigen::Success;
    if (!sym.factored) return false;
    sym.keep_rows_of_factor();
    if (sym.iteration_budget < 0) sym.iteration_budget = iteration_budget(sym, n);
    sym.factor_evaluation = cache.last_evaluation;
    sym.live.assign(n, 1);
    for (int k = 0; k < n; ++k)
      if (is_dead(rows[row_ids[k]])) sym.live[sym.new_of_row[k]] = 0;
    sym.released.clear();
    solution_ = permuted_rhs_;
    sym.solve_in_place(solution_);
    lap(clock, times_.iteration);
  }
  if (sym.last_solution_evaluation != cache.last_evaluation) {  // keep the last evaluation's
    sym.earlier_solution.swap(sym.last_solution);
    sym.earlier_solution_evaluation = sym.last_solution_evaluation;
  }
  sym.last_solution = solution_;
  sym.last_solution_evaluation = cache.last_evaluation;
  for (int k = 0; k < n; ++k) rhs_[k] = solution_[sym.new_of_row[k]];
  return true;
}

// A Coulomb (or normal-floor) re-solve changes the cluster's matrix only by turning the rows R
// of the released contacts into dead rows: their multipliers become 0 and the others solve
// A_SS lambda_S = b_S, where A is the matrix this evaluation factorised. With y = A^-1 b
// (b_R = 0) and the columns Z = A^-1 E_R,
//     lambda = y - Z mu,   mu = (Z_RR)^-1 y_R,
// has lambda_R = 0 and (A lambda)_S = b_S exactly: |R| + 1 solves with the kept factor and an
// |R| x |R| system instead of a numeric factorisation. Applied while the columns cost less than a
// factorisation (release_budget) and checked against the assembled matrix: a residual over
// kRelativeResidual (near-redundant rows make Z_RR ill-conditioned) refactorises instead.
bool RowSystemSolver::solve_released(Pattern& sym, const std::vector<ConstraintRow>& rows,
                                     const std::vector<int>& row_ids,
                                     ClusterFactorization& cache) {
  const int n = static_cast<int>(row_ids.size());
  if (!sym.factored || sym.factor_evaluation != cache.last_evaluation) return false;
  std::vector<int> newly;
  for (int k = 0; k < n; ++k) {
    const int p = sym.new_of_row[k];
    const bool dead = is_dead(rows[row_ids[k]]);
    if (!dead && !sym.live[p]) return false;  // a row came alive: not a release
    if (dead && sym.live[p]) newly.push_back(p);
  }
  if (sym.release_budget < 0) {
    const double solve = 2.0 * static_cast<double>(sym.ldlt.matrixL().nestedExpression().nonZeros()) + n;
    sym.release_budget = static_cast<int>(factorization_multiply_adds(sym) / solve);
  }
  const int m = static_cast<int>(sym.released.size() + newly.size());
  if (m > sym.release_budget) return false;
  std::sort(newly.begin(), newly.end());
  sym.released_columns.conservativeResize(n, m);
  for (std::size_t j = 0; j < newly.size(); ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[newly[j]] = 1.0;
    sym.solve_in_place(e);
    sym.released_columns.col(static_cast<Eigen::Index>(sym.released.size() + j)) = e;
  }
  sym.released.insert(sym.released.end(), newly.begin(), newly.end());
  for (int p : newly) sym.live[p] = 0;

  solution_ = permuted_rhs_;
  for (int p : sym.released) solution_[p] = 0.0;
  sym.solve_in_place(solution_);
  if (m > 0) {
    Eigen::MatrixXd Z_RR(m, m);
    Eigen::VectorXd y_R(m);
    for (int i = 0; i < m; ++i) {
      y_R[i] = solution_[sym.released[i]];
      for (int j = 0; j < m; ++j) Z_RR(i, j) = sym.released_columns(sym.released[i], j);
    }
    const Eigen::VectorXd mu = Z_RR.ldlt().solve(y_R);
    solution_.noalias() -= sym.released_columns * mu;
    for (int p : sym.released) solution_[p] = 0.0;
  }
  const double b_norm = permuted_rhs_.norm();
  residual_ = permuted_rhs_ - sym.A.selfadjointView<Eigen::Upper>() * solution_;
  return residual_.norm() <= kRelativeResidual * b_norm;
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
  preconditioned_ = residual_;
  sym.solve_in_place(preconditioned_);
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
    preconditioned_ = residual_;
    sym.solve_in_place(preconditioned_);
    const double rz_next = residual_.dot(preconditioned_);
    direction_ = preconditioned_ + (rz_next / rz) * direction_;
    rz = rz_next;
  }
}

void RowSystemSolver::assemble_band(const std::vector<ConstraintRow>& rows,
                                    const std::vector<int>& row_ids, int band_width,
                                    BandCholesky& band) {
  const int n = static_cast<int>(row_ids.size());
  auto J_of = [&](int entry) -> const Vec6& {
    const ConstraintRow& row = rows[row_ids[entry / 2]];
    return entry % 2 == 0 ? row.J_a : row.J_b;
  };
  band.reset(n, band_width);
  for (const auto& list : incidence_)  // as in solve_sparse
    for (int e : list) {
      const Vec6& J_e = J_of(e);
      for (int f : list) {
        if (f / 2 > e / 2) break;
        band.at(e / 2, f / 2) += J_e.dot(MJ_[f]);
      }
    }
  for (int k = 0; k < n; ++k) {
    const ConstraintRow& row = rows[row_ids[k]];
    band.at(k, k) = band.at(k, k) * (1.0 + row.relative_compliance) + row.compliance;
  }
}

void RowSystemSolver::solve_chains(const std::vector<ConstraintRow>& rows, const int* first_row,
                                   int count, int rows_per_chain,
                                   const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
                                   std::vector<double>& lambda, int band_width, bool* ok) {
  if (count > BandCholesky::kMaxTogether || rows_per_chain < 1)
    throw std::invalid_argument("RowSystemSolver::solve_chains: at most " +
                                std::to_string(BandCholesky::kMaxTogether) +
                                " chains of at least one row");
  if (static_cast<int>(chain_band_.size()) < count) {
    chain_row_ids_.resize(count);
    chain_band_.resize(count);
    chain_MJ_.resize(count);
    chain_rhs_.resize(count);
  }
  const BandCholesky* bands[BandCholesky::kMaxTogether];
  double* x[BandCholesky::kMaxTogether];
  for (int c = 0; c < count; ++c) {
    std::vector<int>& row_ids = chain_row_ids_[c];
    row_ids.resize(rows_per_chain);
    for (int r = 0; r < rows_per_chain; ++r) row_ids[r] = first_row[c] + r;
    prepare(rows, row_ids, M, V);
    assemble_band(rows, row_ids, band_width, chain_band_[c]);
    release();
    chain_MJ_[c].swap(MJ_);
    chain_rhs_[c].swap(rhs_);
    bands[c] = &chain_band_[c];
    x[c] = chain_rhs_[c].data();
  }
  BandCholesky::factorize_and_solve_together(bands, count, x, ok, chain_lanes_);
  for (int c = 0; c < count; ++c) {
    if (!ok[c]) continue;
    const std::vector<int>& row_ids = chain_row_ids_[c];
    const std::vector<Vec6>& MJ = chain_MJ_[c];
    const std::vector<double>& solution = chain_rhs_[c];
    for (std::size_t k = 0; k < row_ids.size(); ++k) {
      const ConstraintRow& row = rows[row_ids[k]];
      lambda[row_ids[k]] = solution[k];
      V[row.seg_a] += solution[k] * MJ[2 * k];
      V[row.seg_b] += solution[k] * MJ[2 * k + 1];
    }
  }
}

bool RowSystemSolver::solve(const std::vector<ConstraintRow>& rows,
                            const std::vector<int>& row_ids,
                            const std::vector<SegmentMobility>& M, std::vector<Vec6>& V,
                            std::vector<double>& lambda, int band_width,
                            ClusterFactorization* cache, bool rows_only_released) {
  const int n = static_cast<int>(row_ids.size());
  if (n == 0) return true;
  prepare(rows, row_ids, M, V);

  bool ok = true;
  if (band_width >= 0) {
    assemble_band(rows, row_ids, band_width, band_);
    ok = band_.factorize();
    if (ok) band_.solve(rhs_.data());
  } else {
    if (cache) {
      ok = solve_sparse(rows, row_ids, *cache, rows_only_released);
    } else {
      ClusterFactorization transient;
      ok = solve_sparse(rows, row_ids, transient, false);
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
