#include "dynamics/band_cholesky.h"

#include <algorithm>
#include <cmath>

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

}  // namespace flocsim
