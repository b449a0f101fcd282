#include "dynamics/hydrodynamics.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "test_util.h"

namespace flocsim {
namespace {

TEST(Resistance, TendsToOneForASphere) {
  // As e -> 0 every function -> 1 (YH -> 0) with corrections O(e^2) = O(1 - 1/r_e^2).
  for (double r_e : {1.001, 1.0001}) {
    const ResistanceFunctions r = spheroid_resistance(r_e);
    const double e2 = 1.0 - 1.0 / (r_e * r_e);
    for (double v : {r.XA, r.YA, r.XC, r.YC}) EXPECT_NEAR(v, 1.0, 2.0 * e2);
    EXPECT_NEAR(r.YH, 0.0, 2.0 * e2);
  }
}

TEST(Resistance, StrainRatioIsJefferyLambda) {
  // YH/YC = (r_e^2 - 1)/(r_e^2 + 1) exactly; round-off of the closed forms is left (seen
  // 5.7e-16; 5e-14 is allowed).
  for (double r_e : {1.5, 2.0, 5.0, 10.5, 20.0, 100.0}) {
    const ResistanceFunctions r = spheroid_resistance(r_e);
    EXPECT_REL_NEAR(r.YH / r.YC, (r_e * r_e - 1.0) / (r_e * r_e + 1.0), 5e-14) << "r_e " << r_e;
  }
}

TEST(Resistance, SlenderBodyLimit) {
  // Slender-body drag (Batchelor 1970): axial 2 pi L/(ln 2r_e - 1/2), transverse
  // 4 pi L/(ln 2r_e + 1/2), L = 2a. Both are the e -> 1 limit of the closed forms, which differ
  // from them by O(1/r_e^2) at r_e = 1e4: seen 9.0e-9 (XA) and 4.1e-10 (YA); 100x that is
  // allowed.
  const double r_e = 1e4;
  const ResistanceFunctions r = spheroid_resistance(r_e);
  const double lg = std::log(2.0 * r_e);
  EXPECT_REL_NEAR(r.XA, 2.0 / (3.0 * (lg - 0.5)), 1e-6);
  EXPECT_REL_NEAR(r.YA, 4.0 / (3.0 * (lg + 0.5)), 4e-8);
}

TEST(Resistance, TensorsAreSymmetricPositiveDefinite) {
  const Params P = make_params(ModelSpec{});
  const Vec3 p = Vec3(0.3, -0.5, 0.8).normalized();
  for (const Mat3& T : {translational_resistance(P, p), rotational_resistance(P, p)}) {
    EXPECT_LE((T - T.transpose()).norm(), 3e-15 * T.norm());  // seen 2e-17: round-off
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(T);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
  // Mobility is the inverse of the resistance, to round-off (seen 2.3e-16 and 1.5e-15).
  const SegmentMobility M = segment_mobility(P, p);
  EXPECT_LE((M.A_inv * translational_resistance(P, p) - Mat3::Identity()).norm(), 3e-14);
  EXPECT_LE((M.C_inv * rotational_resistance(P, p) - Mat3::Identity()).norm(), 2e-13);
}

TEST(Resistance, FreeSegmentFeelsNoLoad) {
  // The free velocity is the one at which force and torque vanish (round-off: seen 3.7e-17 of
  // the rotational resistance; 4e-15 is allowed).
  const Params P = make_params(ModelSpec{});
  const Vec3 r(3.0, -2.0, 40.0), p = Vec3(0.6, 0.2, -0.7).normalized();
  const Vec6 load = hydrodynamic_load(P, r, p, free_segment_velocity(P, r, p));
  EXPECT_LE(load.norm(), 4e-15 * rotational_resistance(P, p).norm());
}

}  // namespace
}  // namespace flocsim
