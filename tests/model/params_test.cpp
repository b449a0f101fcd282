#include "model/params.h"

#include <cmath>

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

TEST(Params, UFiberRadiusOfCurvature) {
  // Eq. 9 is the mean of the circle through the joints, l / sin(theta/2), and the circle tangent
  // to the segment centres, l / tan(theta/2); for small angles both tend to 2 l / theta.
  const double l = 15.0;
  EXPECT_DOUBLE_EQ(u_fiber_radius(l, 0.6), 0.5 * (l / std::sin(0.3) + l / std::tan(0.3)));
  EXPECT_REL_NEAR(u_fiber_radius(l, 1e-4), 2.0 * l / 1e-4, 1e-8);
  EXPECT_TRUE(std::isinf(u_fiber_radius(l, 0.0)));
}

}  // namespace
}  // namespace flocsim
