// Substeps on demand (Simulation::step, run.max_approach): a step whose solved velocities would
// close a contact gap by more than max_approach h_c is taken as n equal substeps; a step that
// opened a joint by more than Simulation::kRetryJointOpening l is taken again in substeps; a
// step whose gaps closed by more than Simulation::kUnpredictedClosure h_c beyond what the
// velocities at the contact points predicted is taken again in substeps.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "dynamics/segment_distance.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"

namespace flocsim {
namespace {

ModelSpec rod_pair_spec(double dt, double max_approach) {
  ModelSpec spec;
  spec.segments = 1;
  spec.aspect_ratio = 30.0;
  spec.fibers = 2;
  spec.box = 3.0;
  spec.mu_stat = 20.0;
  spec.repulsion = 1.0;  // weak: the shear, not the repulsion, sets how fast the gap closes
  spec.dt = dt;
  spec.max_approach = max_approach;
  return spec;
}

// Two crossed rods: a along the vorticity axis y, b along the extensional axis (1, 0, 1)/sqrt(2)
// with its centre beside a's along the compressional axis n = (1, 0, -1)/sqrt(2), surface gap
// h0 < h_c. The closest points are the two centres, and the shear drives them together at
// n.du = -(2 + h0)/2 b gammadot, little slowed by the weak repulsion.
State approaching_rods(const Params& P, double h0) {
  State s;
  s.segments_per_fiber = 1;
  const Vec3 c(0.5 * P.box_side, 0.5 * P.box_side, 0.5 * P.box_side);
  const Quat along_y = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY());
  const Quat along_extension = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3(1.0, 0.0, 1.0).normalized());
  append_equilibrium_fiber(P, c, along_y, s);
  append_equilibrium_fiber(P, c + (2.0 + h0) * Vec3(1.0, 0.0, -1.0).normalized(), along_extension,
                           s);
  return s;
}

TEST(Substeps, AStepOverTheLimitIsTheSameAsItsSubstepsTakenAsSteps) {
  // At gammadot dt = 0.1 the pair closes ~0.1 b in a step, 0.3 h_c; a limit of 0.05 h_c splits it.
  const double dt = 0.1, h0 = 0.3;
  const Params P = make_params(rod_pair_spec(dt, 0.05));
  Simulation split(P, approaching_rods(P, h0));
  split.step();
  const int n = split.diagnostics().substeps;
  ASSERT_GT(n, 1);
  EXPECT_EQ(split.state().step, 1);
  EXPECT_EQ(split.state().strain, dt);  // exact: strain = step dt after the last substep
  // Independent: n plain steps of dt/n with substeps off. The same solves in the same order, so
  // only the strains at which the box is evaluated differ ((0 + j/n) dt against j (dt/n)), by
  // round-off; 1e-12 b leaves room for that and nothing else.
  const Params P_small = make_params(rod_pair_spec(dt / n, 0.0));
  Simulation plain(P_small, approaching_rods(P_small, h0));
  for (int j = 0; j < n; ++j) {
    plain.step();
    EXPECT_EQ(plain.diagnostics().substeps, 1);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE((split.state().r[i] - plain.state().r[i]).norm(), 1e-12) << "segment " << i;
    EXPECT_LE(split.state().q[i].angularDistance(plain.state().q[i]), 1e-12) << "segment " << i;
  }
  // What the substeps bought: each closes the gap by at most ~ the limit (the velocities of a
  // substep are solved at its start, so 1.5x of the limit leaves room for that change only).
  EXPECT_LE(split.diagnostics().max_approach_per_step, 1.5 * 0.05 * P.h_c);
}

TEST(Substeps, OffOrUnderTheLimitAStepIsOneStep) {
  const double dt = 0.1, h0 = 0.3;
  for (double max_approach : {0.0, 1.0}) {
    const Params P = make_params(rod_pair_spec(dt, max_approach));
    Simulation sim(P, approaching_rods(P, h0));
    sim.step();
    EXPECT_EQ(sim.diagnostics().substeps, 1) << "max_approach " << max_approach;
    // The pair did close by more than the 0.05 h_c of the test above: the limit was what split it.
    EXPECT_GT(sim.diagnostics().max_approach_per_step, 0.05 * P.h_c);
  }
}

// One straight 2-segment fiber along the gradient z, where shear turns it fastest
// (|w| ~ gammadot about y): forward Euler opens its joint by ~ l (|w| dt)^2 per step.
Simulation spinning_fiber(double dt) {
  ModelSpec spec;
  spec.segments = 2;
  spec.fibers = 1;
  spec.box = 2.0;
  spec.theta_eq = spec.phi_eq = 0.0;
  spec.mu_stat = 0.0;
  spec.dt = dt;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = 2;
  append_equilibrium_fiber(P, Vec3::Constant(0.5 * P.box_side), Quat::Identity(), s);
  return Simulation(P, s);
}

TEST(Substeps, AStepThatOpensAJointIsTakenAgainInSubsteps) {
  // gammadot dt = 0.1: the joint opens by ~1e-2 l in one step (each segment closed back by about
  // half of it, over the 1e-3 l that retries), ~6e-4 l in 4 substeps: the step is taken again
  // once and kept as 4 substeps.
  const double dt = 0.1;
  Simulation retried = spinning_fiber(dt);
  retried.step();
  EXPECT_EQ(retried.diagnostics().retries, 1);
  EXPECT_EQ(retried.diagnostics().substeps, 4);
  EXPECT_EQ(retried.state().strain, dt);
  const double l = retried.params().l;
  EXPECT_LE(retried.diagnostics().max_joint_correction, Simulation::kRetryJointOpening * l);
  EXPECT_GT(retried.diagnostics().max_joint_correction, 1e-5 * l);  // it does open, less
  // Independent: 4 plain steps of dt/4, none retried. The same solves in the same order; the
  // strains agree to round-off, so 1e-12 b.
  Simulation plain = spinning_fiber(dt / 4);
  for (int j = 0; j < 4; ++j) {
    plain.step();
    EXPECT_EQ(plain.diagnostics().retries, 0);
    EXPECT_EQ(plain.diagnostics().substeps, 1);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE((retried.state().r[i] - plain.state().r[i]).norm(), 1e-12) << "segment " << i;
    EXPECT_LE(retried.state().q[i].angularDistance(plain.state().q[i]), 1e-12) << "segment " << i;
  }
}

// Two rods 0.1 degree from parallel in the flow-gradient plane, along the extensional axis at
// 45 degrees, a's centre 2.1 b from b's across their plane: the closest points are the rods'
// converging ends, gap 0.048 b, and static friction (mu_stat 1e6) holds the contact. The shear
// turns the two at slightly different rates. Taken with a step the turn makes large, the pair
// see-saws: the contact holds one end while the pair pivots about it and the other end closes,
// then the other; the velocities at the contact point say nothing of the closing end, and the
// pair goes 0.6 b into itself by strain 2 at gammadot dt = 0.1 (0.37 b at 0.05). The reference
// at 0.002 opens from the start (0.330 b at strain 2).
double rod_gap(const Params& P, const State& s) {
  return spherocylinder_contact(s.r[0], axis(s.q[0]), P.l, s.r[1], axis(s.q[1]), P.l).gap;
}

struct SeeSawRun {
  double least_gap, final_gap;
};

SeeSawRun see_saw_run(double dt) {
  ModelSpec spec = rod_pair_spec(dt, 0.5);
  spec.mu_stat = 1e6;
  spec.repulsion = 150.0;  // the paper's F
  const Params P = make_params(spec);
  const double angle = M_PI / 4.0, tilt = 0.1 * M_PI / 180.0;
  const Vec3 p_a(std::cos(angle), 0.0, std::sin(angle));
  const Vec3 p_b(std::cos(angle + tilt), 0.0, std::sin(angle + tilt));
  const Vec3 across(-std::sin(angle), 0.0, std::cos(angle));
  State s;
  s.segments_per_fiber = 1;
  const Vec3 c(0.5 * P.box_side, 0.5 * P.box_side, 0.5 * P.box_side);
  append_equilibrium_fiber(P, c, Quat::FromTwoVectors(Vec3::UnitZ(), p_a), s);
  append_equilibrium_fiber(P, c + 2.1 * across, Quat::FromTwoVectors(Vec3::UnitZ(), p_b), s);
  Simulation sim(P, s);
  SeeSawRun out{rod_gap(P, sim.state()), 0.0};
  const int steps = static_cast<int>(std::lround(2.0 / dt));
  for (int k = 0; k < steps; ++k) {
    sim.step();
    out.least_gap = std::min(out.least_gap, rod_gap(P, sim.state()));
  }
  out.final_gap = rod_gap(P, sim.state());
  return out;
}

TEST(Substeps, NearlyParallelStuckRodsDoNotSeeSawIntoEachOther) {
  const SeeSawRun reference = see_saw_run(0.002);
  EXPECT_GT(reference.least_gap, 0.04);  // the pair never comes closer than it starts
  for (const double dt : {0.1, 0.05}) {
    const SeeSawRun run = see_saw_run(dt);
    EXPECT_GT(run.least_gap, 0.0) << "gammadot dt " << dt;
    // dt 0.02 and 0.1 end within 0.012 b of the reference; the see-saw ends below -0.3 b.
    EXPECT_NEAR(run.final_gap, reference.final_gap, 0.03) << "gammadot dt " << dt;
  }
}

TEST(Substeps, TheLimitIsValidated) {
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    ModelSpec spec = rod_pair_spec(0.1, bad);
    EXPECT_THROW(make_params(spec), ParamError) << bad;
  }
}

}  // namespace
}  // namespace flocsim
