// Shared helpers for the test suites: relative tolerances and small model builders.
#pragma once

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "model/params.h"

namespace flocsim::test {

inline double relative_error(double actual, double expected) {
  return std::abs(actual - expected) / std::max(std::abs(expected), 1e-300);
}

// EXPECT that `actual` is within relative tolerance `tol` of `expected`, printing both.
#define EXPECT_REL_NEAR(actual, expected, tol)                                            \
  EXPECT_LE(::flocsim::test::relative_error((actual), (expected)), (tol))                 \
      << "actual " << (actual) << " expected " << (expected) << " (relative tolerance " \
      << (tol) << ")"

// One free fiber in a large box (no neighbours), the paper's fiber by default.
inline ModelSpec single_fiber_spec() {
  ModelSpec s;
  s.fibers = 1;
  s.box = 4.0;
  s.mu_stat = 0.0;
  return s;
}

}  // namespace flocsim::test
