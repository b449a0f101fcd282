// A very stiff straight chain tumbles like the same chain welded into one rigid body.
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "dynamics/hydrodynamics.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

// Angular velocity of the welded chain with axis p: the 6x6 rigid-body problem assembled from
// the segments' resistances. Segment k sits at R + s_k p, s_k = (2k - N + 1) l, moves with
// V + Omega x s_k p, and feels F_k = A (U(r_k) - v_k), T_k = C (Omega_inf - Omega) + H:E.
// Zero total force and torque about R determine (V, Omega); R = 0 (shear is Galilean in x, z).
Vec3 rigid_chain_angular_velocity(const Params& P, const Vec3& p) {
  const Mat3 A = translational_resistance(P, p), C = rotational_resistance(P, p);
  auto residual = [&](const Vec6& X) {
    Vec6 res = Vec6::Zero();
    for (int k = 0; k < P.N_seg; ++k) {
      const Vec3 d = (2.0 * k - P.N_seg + 1) * P.l * p;
      const Vec3 F = A * (shear_velocity(d) - X.head<3>() - X.tail<3>().cross(d));
      res.head<3>() += F;
      res.tail<3>() += C * (shear_vorticity() - X.tail<3>()) + strain_torque(P, p) + d.cross(F);
    }
    return res;
  };
  const Vec6 b = residual(Vec6::Zero());
  Eigen::Matrix<double, 6, 6> K;
  for (int j = 0; j < 6; ++j) K.col(j) = b - residual(Vec6::Unit(j));
  return K.fullPivLu().solve(b).tail<3>();
}

// Half-periods from successive zero crossings of p_x of an orientation history.
double period_from_crossings(const std::function<Vec3()>& advance, double dt, int crossings_wanted,
                             double t_max) {
  std::vector<double> crossings;
  double t = 0.0, px_prev = advance().x();
  while (static_cast<int>(crossings.size()) < crossings_wanted && t < t_max) {
    const double px = advance().x();
    if ((px_prev < 0.0) != (px < 0.0)) crossings.push_back(t + dt * px_prev / (px_prev - px));
    px_prev = px;
    t += dt;
  }
  if (crossings.size() < 2) return NAN;
  return 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

TEST(RigidLimit, StiffStraightChainTumblesAsOneRigidBody) {
  ModelSpec spec = test::single_fiber_spec();
  spec.segments = 5;
  spec.aspect_ratio = 25.0;  // l = 5, r_e = 3.5: a short chain keeps the test quick
  spec.theta_eq = spec.phi_eq = 0.0;
  spec.stiffness = 1.0;      // fastest (twist) mode ~ 5e3 gammadot: rigid on the flow scale
  spec.dt = 1e-4;
  const Params P = make_params(spec);

  const Vec3 p0 = Vec3(0.05, 0.2, 1.0).normalized();
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(P, Vec3::Constant(P.box_side / 2),
                           Quat::FromTwoVectors(Vec3::UnitZ(), p0), s);
  Simulation sim(P, s);
  auto chain_axis = [&] {
    sim.step();
    const State& st = sim.state();
    return Vec3(st.r.back() - st.r.front()).normalized();
  };
  const double T_chain = period_from_crossings(chain_axis, spec.dt, 3, 400.0);

  // Reference: RK4 on p' = Omega(p) x p with the rigid-body Omega.
  Vec3 p = p0;
  const double h = 1e-3;
  auto rigid_axis = [&] {
    auto f = [&](const Vec3& x) { return rigid_chain_angular_velocity(P, x.normalized()).cross(x); };
    const Vec3 k1 = f(p), k2 = f(p + 0.5 * h * k1), k3 = f(p + 0.5 * h * k2), k4 = f(p + h * k3);
    p = (p + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)).normalized();
    return p;
  };
  const double T_rigid = period_from_crossings(rigid_axis, h, 3, 400.0);
  ASSERT_TRUE(std::isfinite(T_chain) && std::isfinite(T_rigid));
  // What remains is the chain's O(1/S_eff) flexibility and O(dt) error: seen 3.0e-8; 3e-6 is
  // allowed (the bound was 1 %).
  EXPECT_REL_NEAR(T_chain, T_rigid, 3e-6);
  // The welded chain is much slower than one of its segments alone.
  EXPECT_GT(T_rigid, 3.0 * jeffery_period(P.r_e));
}

}  // namespace
}  // namespace flocsim
