#include "model/params.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace flocsim {
namespace {

TEST(Params, DerivedQuantitiesOfThePaperFiber) {
  const Params P = make_params(ModelSpec{});  // Fig. 3(a): r_p 75, N_seg 5, S_eff 0.05, nL^3 20
  EXPECT_DOUBLE_EQ(P.l, 15.0);                 // l = r_p b / N_seg
  EXPECT_DOUBLE_EQ(P.L, 150.0);                // L = 2 l N_seg = r_p d
  EXPECT_DOUBLE_EQ(P.EI, 0.05 * std::pow(150.0, 4));
  EXPECT_DOUBLE_EQ(P.kappa_b, P.EI / 30.0);
  EXPECT_DOUBLE_EQ(P.kappa_t, 0.67 * P.kappa_b);
  EXPECT_DOUBLE_EQ(P.r_e, 0.7 * 75.0 / 5.0);
  EXPECT_DOUBLE_EQ(P.box_side, 225.0);
  EXPECT_EQ(P.N_fib, 68);  // round(20 * 1.5^3) = round(67.5)
  EXPECT_DOUBLE_EQ(P.F_rep, 900.0 * M_PI * 15.0);  // F = 900 pi eta0 l b gammadot
}

TEST(Params, FixedFiberCountOverridesConcentration) {
  ModelSpec s;
  s.fibers = 160;
  s.box = 2.0;
  const Params P = make_params(s);
  EXPECT_EQ(P.N_fib, 160);
  EXPECT_NEAR(P.number_density * std::pow(P.L, 3), 20.0, 1e-12);
}

TEST(Params, AnisotropicStiffness) {
  ModelSpec s;
  s.stiffness_hard = 0.25;
  const Params P = make_params(s);
  EXPECT_DOUBLE_EQ(P.kappa_hard / P.kappa_b, 5.0);
  EXPECT_TRUE(P.anisotropic());
}

TEST(Params, RejectsOutOfRangeWithKeyValueAndRange) {
  ModelSpec s;
  s.box = 0.5;
  try {
    make_params(s);
    FAIL() << "expected ParamError";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "suspension.box");
    EXPECT_EQ(e.value(), "0.5");
    EXPECT_NE(std::string(e.what()).find("[1, 20]"), std::string::npos) << e.what();
  }
  s = ModelSpec{};
  s.segments = 0;
  EXPECT_THROW(make_params(s), ParamError);
  s = ModelSpec{};
  s.dt = -1e-4;
  EXPECT_THROW(make_params(s), ParamError);
  s = ModelSpec{};
  s.aspect_ratio = 1.2;  // r_e = 0.7 * 1.2 / 5 < 1: not a prolate segment
  EXPECT_THROW(make_params(s), ParamError);
}

// The closed forms of DESIGN §4.2 (Kim & Karrila 1991, ch. 3) in long double (64-bit mantissa),
// with e^2 = (r_e - 1)(r_e + 1)/r_e^2 so that no digit of r_e - 1 is lost.
struct LongResistance {
  long double XA, YA, XC, YC, YH;
};
LongResistance closed_forms_long(double r_e_double) {
  const long double r_e = r_e_double;
  const long double e2 = (r_e - 1.0L) * (r_e + 1.0L) / (r_e * r_e);
  const long double e = std::sqrt(e2), e3 = e2 * e, e5 = e3 * e2;
  // log1p: Lg ~ 2e is then exact to relative round-off, where log((1+e)/(1-e)) errs by the
  // absolute round-off of its argument, 1e-19 / e^3 relative in the denominators.
  const long double Lg = std::log1p(2.0L * e / (1.0L - e));
  return {(8.0L / 3.0L) * e3 / (-2.0L * e + (1.0L + e2) * Lg),
          (16.0L / 3.0L) * e3 / (2.0L * e + (3.0L * e2 - 1.0L) * Lg),
          (4.0L / 3.0L) * e3 * (1.0L - e2) / (2.0L * e - (1.0L - e2) * Lg),
          (4.0L / 3.0L) * e3 * (2.0L - e2) / (-2.0L * e + (1.0L + e2) * Lg),
          (4.0L / 3.0L) * e5 / (-2.0L * e + (1.0L + e2) * Lg)};
}

double rel(double actual, long double expected) {
  return static_cast<double>(std::abs((actual - expected) / expected));
}

TEST(Resistance, NearSphereSeriesEqualsTheClosedFormsInLongDouble) {
  // Expanding the closed forms in e: XA = 1 - 2/5 e^2, YA = 1 - 3/10 e^2, XC = 1 - 6/5 e^2,
  // YC = 1 - 9/10 e^2, YH = e^2/2, each + O(e^4). At r_e = 1 + 1e-7 (e = 4.5e-4) the double
  // closed forms keep ~5 digits, the long double ones ~13 (round-off 1e-19 / e^2 in the
  // denominators); the series' truncation there is O(e^4) relative to its last term, 1e-14.
  // Seen: <= 2.0e-13 for all five; 2e-11 is allowed. A wrong O(e^2) coefficient is off by
  // > 1e-8 (by 0.1 e^2 = 2e-8 per 0.1 of a coefficient; YH by 20 % per 0.1).
  // At e = 9e-3, below the switch to the closed forms at 1e-2, the series' own truncation
  // sets the error: seen <= 2.5e-14 for XA..YC and 6.4e-10 for YH (its O(e^4) term relative to
  // e^2/2, 17/350 e^6 / (e^2/2) = 0.1 e^4); 3e-12 and 6e-8 are allowed.
  struct Point {
    double r_e, tolerance_1, tolerance_YH;
  };
  for (const Point& pt : {Point{1.0 + 1e-7, 2e-11, 2e-11}, Point{1.0000405, 3e-12, 6e-8}}) {
    const ResistanceFunctions r = spheroid_resistance(pt.r_e);
    const LongResistance x = closed_forms_long(pt.r_e);
    EXPECT_LE(rel(r.XA, x.XA), pt.tolerance_1) << "XA at r_e " << pt.r_e;
    EXPECT_LE(rel(r.YA, x.YA), pt.tolerance_1) << "YA at r_e " << pt.r_e;
    EXPECT_LE(rel(r.XC, x.XC), pt.tolerance_1) << "XC at r_e " << pt.r_e;
    EXPECT_LE(rel(r.YC, x.YC), pt.tolerance_1) << "YC at r_e " << pt.r_e;
    EXPECT_LE(rel(r.YH, x.YH), pt.tolerance_YH) << "YH at r_e " << pt.r_e;
  }
  // The leading coefficients themselves, from the series' own definition (independent of the
  // long double forms): (1 - XC)/e^2 -> 6/5 and YH/e^2 -> 1/2.
  const double r_e = 1.0 + 1e-7;
  const double e2 = (r_e - 1.0) * (r_e + 1.0) / (r_e * r_e);
  const ResistanceFunctions r = spheroid_resistance(r_e);
  EXPECT_NEAR((1.0 - r.XC) / e2, 1.2, 1e-6);
  EXPECT_NEAR(r.YH / e2, 0.5, 1e-6);
  EXPECT_NEAR((1.0 - r.XA) / e2, 0.4, 1e-6);
  EXPECT_NEAR((1.0 - r.YA) / e2, 0.3, 1e-6);
  EXPECT_NEAR((1.0 - r.YC) / e2, 0.9, 1e-6);
}

TEST(Resistance, ModerateAspectRatiosMatchPerrinsFrictionCoefficients) {
  // An independent form of the same exact results: Perrin's (1934) friction coefficients of a
  // prolate spheroid of semi-axes a > b, in a and b rather than e, with
  // S = 2 (a^2 - b^2)^(-1/2) ln[(a + (a^2 - b^2)^(1/2)) / b]:
  //   translation along / across the axis  16 pi (a^2 - b^2) / [(2a^2 - b^2) S - 2a],
  //                                        32 pi (a^2 - b^2) / [(2a^2 - 3b^2) S + 2a],
  //   rotation about / across the axis     (32 pi / 3) (a^2 - b^2) b^2 / (2a - b^2 S),
  //                                        (32 pi / 3) (a^4 - b^4) / [(2a^2 - b^2) S - 2a],
  // (eta0 = 1) which are 6 pi a XA, 6 pi a YA, 8 pi a^3 XC and 8 pi a^3 YC; and Jeffery's
  // YH = YC (r_e^2 - 1)/(r_e^2 + 1). Evaluated in long double at a = 1, b = 1/r_e. The double
  // closed forms agree to their round-off: seen <= 7e-15 for XA, YA, YC, YH and 1.1e-13 for XC
  // (at r_e = 50: XC falls as 1/r_e^2 while the terms of its denominator stay O(1)); 7e-13 and
  // 1e-11 are allowed. Kim & Karrila's e and Perrin's S share no intermediate, so a changed
  // term in any one closed form shows here.
  for (double r_e : {1.5, 3.0, 10.5, 21.0, 50.0}) {
    const ResistanceFunctions r = spheroid_resistance(r_e);
    const long double a = 1.0L, b = 1.0L / static_cast<long double>(r_e);
    const long double a2 = a * a, b2 = b * b, c = std::sqrt(a2 - b2);
    const long double S = 2.0L / c * std::log((a + c) / b);
    const long double pi = 3.141592653589793238462643383279502884L;
    const long double XA = 16.0L * pi * (a2 - b2) / ((2.0L * a2 - b2) * S - 2.0L * a) / (6.0L * pi * a);
    const long double YA =
        32.0L * pi * (a2 - b2) / ((2.0L * a2 - 3.0L * b2) * S + 2.0L * a) / (6.0L * pi * a);
    const long double XC =
        (32.0L * pi / 3.0L) * (a2 - b2) * b2 / (2.0L * a - b2 * S) / (8.0L * pi * a * a2);
    const long double YC = (32.0L * pi / 3.0L) * (a2 * a2 - b2 * b2) /
                           ((2.0L * a2 - b2) * S - 2.0L * a) / (8.0L * pi * a * a2);
    const long double re2 = static_cast<long double>(r_e) * r_e;
    const long double YH = YC * (re2 - 1.0L) / (re2 + 1.0L);
    const double tolerance = 7e-13;
    EXPECT_LE(rel(r.XA, XA), tolerance) << "XA at r_e " << r_e;
    EXPECT_LE(rel(r.YA, YA), tolerance) << "YA at r_e " << r_e;
    EXPECT_LE(rel(r.XC, XC), 1e-11) << "XC at r_e " << r_e;
    EXPECT_LE(rel(r.YC, YC), tolerance) << "YC at r_e " << r_e;
    EXPECT_LE(rel(r.YH, YH), tolerance) << "YH at r_e " << r_e;
  }
}

TEST(Params, UFiberRadiusOfCurvature) {
  // Eq. 9 is the mean of the circle through the joints, l / sin(theta/2), and the circle tangent
  // to the segment centres, l / tan(theta/2); for small angles both tend to 2 l / theta.
  const double l = 15.0;
  EXPECT_DOUBLE_EQ(u_fiber_radius(l, 0.6), 0.5 * (l / std::sin(0.3) + l / std::tan(0.3)));
  EXPECT_REL_NEAR(u_fiber_radius(l, 1e-4), 2.0 * l / 1e-4, 1e-8);
  EXPECT_TRUE(std::isinf(u_fiber_radius(l, 0.0)));
}

TEST(UFiberCurvature, Eq9AndBackAgainstHandValues) {
  // l = 15 (N_seg 5, r_p 75), theta_eq = 0.8: Eq. 9 by hand, 0.5 (15 / sin 0.4 + 15 / tan 0.4)
  // = 0.5 (38.51899 + 35.47834) = 36.99866 b, so b/R_U = 0.0270280. theta_eq = pi gives the
  // half circle through the joints, R_U = l/2: b/R_U = 2/l, the largest allowed.
  EXPECT_NEAR(u_fiber_radius(15.0, 0.8), 36.99866, 1e-5);
  EXPECT_NEAR(u_fiber_curvature(15.0, 0.8), 0.0270280, 1e-7);
  EXPECT_NEAR(u_fiber_curvature(15.0, 0.8), 1.0 / u_fiber_radius(15.0, 0.8), 1e-15);
  EXPECT_EQ(u_fiber_curvature(15.0, 0.0), 0.0);
  EXPECT_NEAR(u_fiber_curvature(15.0, std::numbers::pi), 2.0 / 15.0, 1e-15);
  for (const double theta : {0.05, 0.3, 0.6, 0.8, 1.5, 3.0})
    EXPECT_NEAR(theta_eq_for_curvature(15.0, u_fiber_curvature(15.0, theta)), theta, 1e-13);
  EXPECT_NEAR(theta_eq_for_curvature(25.0, 0.02), 4.0 * std::atan(0.25), 1e-15);  // N_seg 3
  EXPECT_THROW(theta_eq_for_curvature(15.0, 0.2), ParamError);   // beyond 2/l
  EXPECT_THROW(theta_eq_for_curvature(15.0, -0.01), ParamError);
}

TEST(CrowdingFactor, StraightCylindersAtTheFig3Concentration) {
  // N = (2/3) C_v r_p^2 with C_v = n pi (L / 2 r_p)^2 L: at nL^3 = 20, r_p = 75, a box of side
  // 300 b holds 160 fibers of L = 150 b, volume pi 1^2 150 each: C_v = 160 * 471.24 / 2.7e7 =
  // 2.7925e-3, N = (2/3) 2.7925e-3 * 5625 = 10.472 = (pi/6) 20.
  const double C_v = 160.0 * std::numbers::pi * 150.0 / std::pow(300.0, 3);
  EXPECT_NEAR(crowding_factor(20.0), 2.0 / 3.0 * C_v * 75.0 * 75.0, 1e-12);
  EXPECT_NEAR(crowding_factor(20.0), 10.4720, 1e-4);
}

}  // namespace
}  // namespace flocsim
