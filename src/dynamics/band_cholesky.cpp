#include "dynamics/band_cholesky.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flocsim {

void BandCholesky::reset(int n, int w) {
  n_ = n;
  w_ = std::max(0, std::min(w, n - 1));
  band_.assign(static_cast<std::size_t>(n_) * (w_ + 1), 0.0);
}

bool BandCholesky::factorize() {
  for (int i = 0; i < n_; ++i) {
    const int j0 = std::max(0, i - w_);
    for (int j = j0; j <= i; ++j) {
      double sum = at(i, j);
      for (int k = std::max(j0, j - w_); k < j; ++k) sum -= L(i, k) * L(j, k);
      if (i == j) {
        if (!(sum > 0.0)) return false;
        at(i, i) = std::sqrt(sum);
      } else {
        at(i, j) = sum / L(j, j);
      }
    }
  }
  return true;
}

void BandCholesky::solve(double* x) const {
  for (int i = 0; i < n_; ++i) {  // L y = b
    double sum = x[i];
    for (int k = std::max(0, i - w_); k < i; ++k) sum -= L(i, k) * x[k];
    x[i] = sum / L(i, i);
  }
  for (int i = n_ - 1; i >= 0; --i) {  // L^T x = y
    double sum = x[i];
    for (int k = i + 1; k <= std::min(n_ - 1, i + w_); ++k) sum -= L(k, i) * x[k];
    x[i] = sum / L(i, i);
  }
}

namespace {
// Bands side by side are stored interleaved, entry by entry, kLanes values each (unused lanes
// repeat the first band), so that each operation of the factorisation is one short loop over
// contiguous lanes, which the compiler turns into vector instructions: the same IEEE operations
// per lane as the scalar code (no fused multiply-adds: -ffp-contract=off).
constexpr int kLanes = 4;

std::size_t band_entry(int i, int j, int w) {
  return static_cast<std::size_t>(i) * (w + 1) + (j - i + w);
}

void factorize_lanes(double* L, int n, int w, bool* ok) {
  for (int b = 0; b < kLanes; ++b) ok[b] = true;
  double sum[kLanes];
  for (int i = 0; i < n; ++i) {
    const int j0 = std::max(0, i - w);
    for (int j = j0; j <= i; ++j) {
      double* ij = L + kLanes * band_entry(i, j, w);
      for (int b = 0; b < kLanes; ++b) sum[b] = ij[b];
      for (int k = std::max(j0, j - w); k < j; ++k) {
        const double* ik = L + kLanes * band_entry(i, k, w);
        const double* jk = L + kLanes * band_entry(j, k, w);
        for (int b = 0; b < kLanes; ++b) sum[b] -= ik[b] * jk[b];
      }
      if (i == j) {
        for (int b = 0; b < kLanes; ++b) {
          if (!(sum[b] > 0.0)) ok[b] = false;
          ij[b] = std::sqrt(sum[b]);
        }
      } else {
        const double* jj = L + kLanes * band_entry(j, j, w);
        for (int b = 0; b < kLanes; ++b) ij[b] = sum[b] / jj[b];
      }
    }
  }
}

void solve_lanes(const double* L, int n, int w, double* x) {
  double sum[kLanes];
  for (int i = 0; i < n; ++i) {  // L y = b
    for (int b = 0; b < kLanes; ++b) sum[b] = x[kLanes * i + b];
    for (int k = std::max(0, i - w); k < i; ++k) {
      const double* ik = L + kLanes * band_entry(i, k, w);
      for (int b = 0; b < kLanes; ++b) sum[b] -= ik[b] * x[kLanes * k + b];
    }
    const double* ii = L + kLanes * band_entry(i, i, w);
    for (int b = 0; b < kLanes; ++b) x[kLanes * i + b] = sum[b] / ii[b];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    for (int b = 0; b < kLanes; ++b) sum[b] = x[kLanes * i + b];
    for (int k = i + 1; k <= std::min(n - 1, i + w); ++k) {
      const double* ki = L + kLanes * band_entry(k, i, w);
      for (int b = 0; b < kLanes; ++b) sum[b] -= ki[b] * x[kLanes * k + b];
    }
    const double* ii = L + kLanes * band_entry(i, i, w);
    for (int b = 0; b < kLanes; ++b) x[kLanes * i + b] = sum[b] / ii[b];
  }
}

void check_together(const BandCholesky* const* bands, int count) {
  if (count > BandCholesky::kMaxTogether)
    throw std::invalid_argument("BandCholesky: too many bands together");
  for (int b = 1; b < count; ++b)
    if (bands[b]->size() != bands[0]->size() || bands[b]->bandwidth() != bands[0]->bandwidth())
      throw std::invalid_argument("BandCholesky: bands of different shapes together");
}
}  // namespace

void BandCholesky::factorize_and_solve_together(const BandCholesky* const* bands, int count,
                                                double* const* x, bool* ok,
                                                std::vector<double>& scratch) {
  check_together(bands, count);
  for (int first = 0; first < count; first += kLanes) {
    const int m = std::min(kLanes, count - first);
    const int n = bands[first]->n_, w = bands[first]->w_;
    const std::size_t entries = bands[first]->band_.size();
    scratch.resize(kLanes * (entries + static_cast<std::size_t>(n)));
    double* lanes = scratch.data();
    double* solutions = lanes + kLanes * entries;
    for (int b = 0; b < kLanes; ++b) {
      const int from = first + std::min(b, m - 1);
      const double* band = bands[from]->band_.data();
      for (std::size_t e = 0; e < entries; ++e) lanes[kLanes * e + b] = band[e];
      for (int i = 0; i < n; ++i) solutions[kLanes * i + b] = x[from][i];
    }
    bool lane_ok[kLanes];
    factorize_lanes(lanes, n, w, lane_ok);
    solve_lanes(lanes, n, w, solutions);
    for (int b = 0; b < m; ++b) {
      ok[first + b] = lane_ok[b];
      if (lane_ok[b])
        for (int i = 0; i < n; ++i) x[first + b][i] = solutions[kLanes * i + b];
    }
  }
}

}  // namespace flocsim
