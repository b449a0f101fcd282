// Orientation tensor <pp>: exact for aligned fibers, I/3 within statistical error for isotropic
// orientations, unit trace always.
#include "metrics/orientation.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace flocsim {
namespace {

// Uniform random rotation: a normalised 4-d Gaussian is uniform on S^3.
Quat random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

TEST(Orientation, FibersAlongFlowGiveDiag100) {
  // R_y(pi/2) takes e3 to e1; a spin about the segment's own axis must not matter.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> spin(0.0, 2.0 * std::numbers::pi);
  std::vector<Quat> q;
  for (int i = 0; i < 50; ++i) {
    q.emplace_back(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitY()) *
                   Eigen::AngleAxisd(spin(rng), Vec3::UnitZ()));
  }
  const Mat3 pp = orientation_tensor(q);
  // Rounding of a few unit-vector products only.
  EXPECT_LT((pp - Vec3(1, 0, 0).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(), 1e-14)
      << pp;
}

TEST(Orientation, IsotropicOrientationsGiveOneThirdIdentity) {
  std::mt19937_64 rng(12);
  constexpr int kSegments = 100000;
  std::vector<Quat> q(kSegments);
  for (Quat& qi : q) qi = random_rotation(rng);
  const Mat3 pp = orientation_tensor(q);

  // For p uniform on the sphere, var(p_x^2) = 1/5 - 1/9 = 4/45 and var(p_x p_z) = 1/15, so the
  // standard errors are sqrt(4/45 / N) = 9.4e-4 and sqrt(1/15 / N) = 8.2e-4. Allow 4 of them.
  const double se_diag = std::sqrt(4.0 / 45.0 / kSegments);
  const double se_off = std::sqrt(1.0 / 15.0 / kSegments);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double expected = i == j ? 1.0 / 3.0 : 0.0;
      EXPECT_NEAR(pp(i, j), expected, 4.0 * (i == j ? se_diag : se_off)) << i << j;
    }
  }
  EXPECT_NEAR(pp.trace(), 1.0, 1e-12);  // |p| = 1 for every segment, up to rounding
  EXPECT_EQ((pp - pp.transpose()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Orientation, StateOverloadAveragesEverySegment) {
  // Two segments along x, one along y, one along z: <pp> = diag(1/2, 1/4, 1/4).
  State s;
  s.segments_per_fiber = 2;
  s.r.assign(4, Vec3::Zero());
  const Quat to_x(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitY()));
  const Quat to_y(Eigen::AngleAxisd(-std::numbers::pi / 2, Vec3::UnitX()));
  s.q = {to_x, to_x, to_y, Quat::Identity()};
  const Mat3 pp = orientation_tensor(s);
  EXPECT_LT((pp - Vec3(0.5, 0.25, 0.25).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(),
            1e-15)
      << pp;
  EXPECT_NEAR(pp.trace(), 1.0, 1e-15);
}

TEST(Orientation, RejectsNoSegments) {
  EXPECT_THROW(orientation_tensor(std::span<const Quat>{}), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim
