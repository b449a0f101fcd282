// Cholesky factorisation of a symmetric positive definite band matrix, O(n w^2).
// A joint-constraint system J M J^T of one fiber is block tridiagonal in joint order: with
// k rows per joint its half-bandwidth is w = 2k - 1, so one fiber costs O(N_seg).
#pragma once

#include <vector>

namespace flocsim {

class BandCholesky {
 public:
  // Zeroed n x n matrix of half-bandwidth w (entries with |i - j| > w are structurally zero).
  void reset(int n, int w);
  int size() const { return n_; }
  int bandwidth() const { return w_; }

  // Lower triangle entry (i >= j, i - j <= w).
  double& at(int i, int j) { return band_[static_cast<std::size_t>(i) * (w_ + 1) + (j - i + w_)]; }

  // Factorises in place into L L^T. Returns false if a pivot is not positive.
  bool factorize();
  // Solves L L^T x = b in place.
  void solve(double* x) const;

  // Several bands of one size and bandwidth (lone fibers of one length), each solved for its
  // right-hand side x[b] exactly as factorize() then solve() solve it, the same operations in the
  // same order, but side by side: one band's factorisation is a dependent chain of subtractions
  // and divisions, and a few independent chains run as vector instructions. The bands are left
  // as they are (their factors are not kept); ok[b] receives what factorize() returns for band b,
  // and a band that fails keeps its x[b]. `scratch` is reused from call to call. At most
  // kMaxTogether bands.
  static constexpr int kMaxTogether = 8;
  static void factorize_and_solve_together(const BandCholesky* const* bands, int count,
                                           double* const* x, bool* ok,
                                           std::vector<double>& scratch);

 private:
  double L(int i, int j) const {
    return band_[static_cast<std::size_t>(i) * (w_ + 1) + (j - i + w_)];
  }
  int n_ = 0, w_ = 0;
  std::vector<double> band_;
};

}  // namespace flocsim
