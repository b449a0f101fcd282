// The implicit normal force where its linearisation turns tensile (contacts.h,
// Simulation::solve_cluster): the end-of-step force F_N(h) - k dt dh/dt of a pair pulled apart
// by more than 1/(a dt) per unit time would be tensile. A purely repulsive law is linearised
// again about the predicted end gap (Newton's method) and ends with its own force there; with
// attraction the floor holds the force at min(0, least F_N on [0, h_c]).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "dynamics/contacts.h"
#include "dynamics/hydrodynamics.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"
#include "test_util.h"

namespace flocsim {
namespace {

ModelSpec rod_pair_spec(double dt) {
  ModelSpec spec;
  spec.segments = 1;
  spec.aspect_ratio = 30.0;  // l = 30, r_e = 21
  spec.fibers = 2;
  spec.box = 3.0;
  spec.mu_stat = 20.0;
  spec.dt = dt;
  return spec;
}

// Two parallel rods along the vorticity axis y, b beside a along the extensional axis
// (1, 0, 1)/sqrt(2) with surface gap h0: the shear pulls them apart at n.du = (2 + h0)/2 b
// gammadot (u = (z, 0, 0), so du = (dz, 0, 0), n.du = dz/sqrt(2)). Spinning about y moves the
// contact points only tangentially.
State separating_rods(const Params& P, double h0) {
  State s;
  s.segments_per_fiber = 1;
  const Vec3 c(0.5 * P.box_side, 0.5 * P.box_side, 0.5 * P.box_side);
  const Quat along_y = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY());
  append_equilibrium_fiber(P, c, along_y, s);
  append_equilibrium_fiber(P, c + (2.0 + h0) * Vec3(1.0, 0.0, 1.0).normalized(), along_y, s);
  return s;
}

// Gap change over the step of the one contact of `sim`, dt n.(u_b - u_a) [b], from the solved
// velocities at the contact points (the pair lies far from the box faces).
double gap_change(const Simulation& sim) {
  const Contact& c = sim.contacts()[0];
  const auto& V = sim.velocities();
  const Vec3 u_a = V[c.seg_a].head<3>() + V[c.seg_a].tail<3>().cross(c.G_a);
  const Vec3 u_b = V[c.seg_b].head<3>() + V[c.seg_b].tail<3>().cross(c.G_b);
  return sim.params().spec.dt * c.n.dot(u_b - u_a);
}

TEST(NormalFloor, PairPulledApartEndsTheStepWithTheLawsOwnForceAtItsEndGap) {
  // k = a F_N = 20 F_N, so at gammadot dt = 0.1 the force linearised about the start gap is
  // F_N (1 - 20 dt n.du_free) / (1 + ...) with 20 dt n.du_free = 2.05: tensile. Linearised
  // again about the end gap the solve predicts (Newton's method on the backward-Euler force),
  // the pair ends the step with the exponential law's own force at its end gap, repulsive and
  // below the start force. Independent check: F(h0 + dh) from normal_force() at the gap change
  // dh of the solved velocities; Newton's quadratic convergence leaves 1e-9 after a few passes.
  for (const double mu_stat : {20.0, std::numeric_limits<double>::infinity()}) {
    const double h0 = 0.05;
    ModelSpec spec = rod_pair_spec(0.1);
    spec.mu_stat = mu_stat;
    const Params P = make_params(spec);
    Simulation sim(P, separating_rods(P, h0));
    sim.evaluate();
    ASSERT_EQ(sim.contacts().size(), 1u);
    const Contact& c = sim.contacts()[0];
    EXPECT_EQ(sim.diagnostics().normal_floor_binds, 0);
    EXPECT_EQ(sim.diagnostics().normal_relinearized, 1);
    const double dh = gap_change(sim);
    EXPECT_GT(dh, 0.0);
    EXPECT_GT(c.F_N, 0.0);
    EXPECT_LT(c.F_N, normal_force(P, h0));
    EXPECT_REL_NEAR(c.F_N, normal_force(P, h0 + dh), 1e-9);
    // The repulsion adds to the shear's separation: the rods end further apart than free rods
    // (dt n.du_free = 0.1025 b), here by 0.31 b, where the start-gap linearisation's tangent
    // reaches zero force at 1/a = 0.05 b beyond the start.
    EXPECT_GT(dh, 0.1 * (2.0 + h0) / 2.0);
    // Friction holds within its Coulomb bound on the repulsive force.
    if (c.stuck) {
      EXPECT_LE(c.friction.norm(), mu_stat * c.F_N * (1.0 + 1e-12));
    }
  }
}

TEST(NormalFloor, RepulsionGapInvertsTheLaw) {
  const Params P = make_params(rod_pair_spec(1e-3));
  for (const double h : {-1.5, -0.2, 0.0, 0.1, 0.33, 1.2})
    EXPECT_NEAR(repulsion_gap(P, normal_force(P, h)), h, 1e-12) << h;
}

TEST(NormalFloor, OverlappingPairKeepsItsRepulsionWhereItsLinearisationTurnsTensile) {
  // Rods overlapping by 1 b (h0 = -1: F e^20 at the start), pulled apart by the shear at
  // gammadot dt = 0.1: the start-gap linearisation ends tensile. A floor of 0 would let them
  // move as free rods, separating by only dt n.du_free = 0.05 b and staying overlapped without
  // any force; the law's own force pushes them apart, out of the overlap within the step, and
  // at its end the force is that of the end gap (to Newton's 1e-9).
  const double h0 = -1.0;
  const Params P = make_params(rod_pair_spec(0.1));
  Simulation sim(P, separating_rods(P, h0));
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  const Contact& c = sim.contacts()[0];
  EXPECT_EQ(sim.diagnostics().normal_floor_binds, 0);
  const double dh = gap_change(sim);
  EXPECT_GT(dh, 10.0 * 0.1 * (2.0 + h0) / 2.0);
  EXPECT_GT(h0 + dh, 0.0);  // the overlap resolved within the (long) step
  EXPECT_GT(c.F_N, 0.0);
  EXPECT_REL_NEAR(c.F_N, normal_force(P, h0 + dh), 1e-9);
}

TEST(NormalFloor, DoesNotBindAtTheProductionStep) {
  // At gammadot dt = 1e-3 the same pair ends the step pushed apart, F_N > 0, and the floor is
  // not used: the implicit force is the linearised law (contacts_test checks its value).
  const Params P = make_params(rod_pair_spec(1e-3));
  Simulation sim(P, separating_rods(P, 0.05));
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  EXPECT_EQ(sim.diagnostics().normal_floor_binds, 0);
  EXPECT_GT(sim.contacts()[0].F_N, 0.0);
  EXPECT_LT(sim.contacts()[0].F_N, normal_force(P, 0.05));  // pulled apart: below F(h)
}

TEST(NormalFloor, WithAttractionIsTheLeastForceOfTheLaw) {
  // A_N = 9 (Sec. 3.5): 6 pi l [150 exp(-20 h) - 9 exp(-35 h^2)] has its least value inside the
  // contact range. Independent minimum: golden-section search on the attractive root interval.
  ModelSpec spec = rod_pair_spec(0.1);
  spec.attraction = 9.0;
  const Params P = make_params(spec);
  double lo = 0.2, hi = P.h_c;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
    if (normal_force(P, x1) < normal_force(P, x2))
      hi = x2;
    else
      lo = x1;
  }
  const double least = normal_force(P, 0.5 * (lo + hi));
  ASSERT_LT(least, 0.0);
  // The pair pulled apart ends the step at the floor: the well's depth, never more tensile.
  // The floor is the least of 4097 samples of [0, h_c], within a grid step (8e-5 b) of the
  // minimum, so ~1e-7 |F| above it (measured 1.1e-7); 1e-5 is 100 times that.
  Simulation sim(P, separating_rods(P, 0.05));
  sim.evaluate();
  ASSERT_EQ(sim.contacts().size(), 1u);
  EXPECT_EQ(sim.diagnostics().normal_floor_binds, 1);
  EXPECT_GE(sim.contacts()[0].F_N, least);
  EXPECT_REL_NEAR(sim.contacts()[0].F_N, least, 1e-5);
}

}  // namespace
}  // namespace flocsim
