// Rigid fibers (N_seg = 1) in simple shear against Jeffery's (1922) closed-form orbits.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/hydrodynamics.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

// Orbit constant of Jeffery's equation in our axes (flow x, gradient z, vorticity y): the
// unnormalised u with p = u/|u| obeys u_x' = (1+lambda)/2 u_z, u_z' = -(1-lambda)/2 u_x,
// u_y' = 0, so ((1-lambda) p_x^2 + (1+lambda) p_z^2) / p_y^2 is conserved.
double orbit_constant(const Vec3& p, double lambda) {
  return ((1.0 - lambda) * p.x() * p.x() + (1.0 + lambda) * p.z() * p.z()) / (p.y() * p.y());
}

class Jeffery : public ::testing::TestWithParam<double> {};

TEST_P(Jeffery, TumblingPeriodAndOrbitConstant) {
  const double r_e = GetParam();
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 1;
  spec.aspect_ratio = 40.0;
  spec.equivalent_aspect_ratio = r_e;
  spec.integrator = Integrator::heun;
  spec.dt = 2e-3;
  const Params P = make_params(spec);
  const double lambda = (r_e * r_e - 1.0) / (r_e * r_e + 1.0);

  State s;
  s.segments_per_fiber = 1;
  const Vec3 p0 = Vec3(0.1, 0.3, 1.0).normalized();
  append_equilibrium_fiber(P, Vec3::Constant(P.box_side / 2), Quat::FromTwoVectors(Vec3::UnitZ(), p0),
                           s);
  Simulation sim(P, s);
  const double C0 = orbit_constant(p0, lambda);

  // p_x crosses zero every half period; time them by linear interpolation.
  const double T = jeffery_period(r_e);
  std::vector<double> crossings;
  double worst_C = 0.0;
  double px_prev = axis(sim.state().q[0]).x();
  while (sim.state().strain < 3.2 * T) {
    const double t0 = sim.state().strain;
    sim.step();
    const Vec3 p = axis(sim.state().q[0]);
    if ((px_prev < 0.0) != (p.x() < 0.0))
      crossings.push_back(t0 + spec.dt * px_prev / (px_prev - p.x()));
    px_prev = p.x();
    worst_C = std::max(worst_C, test::relative_error(orbit_constant(p, lambda), C0));
  }
  ASSERT_GE(crossings.size(), 5u);
  const double measured = 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  // Heun at gammadot dt = 2e-3 and the linear interpolation of the crossings: seen <= 1.6e-7
  // over the r_e tested; 2e-5 is allowed (the bound was 0.5 %).
  EXPECT_REL_NEAR(measured, T, 2e-5) << "r_e " << r_e;
  // The orbit constant is conserved by the exact dynamics; the integrator drifts by at most
  // 9.7e-7 over three periods (seen); 1e-4 is allowed.
  EXPECT_LE(worst_C, 1e-4) << "r_e " << r_e;
}

INSTANTIATE_TEST_SUITE_P(AspectRatios, Jeffery, ::testing::Values(2.0, 5.0, 10.5, 20.0));

}  // namespace
}  // namespace flocsim
