// The cluster solve on a real floc: the Fig. 3(a) suspension in a 2 L box at strain 150
// (tests/data/fig3a_floc_state.h5, 160 fibers, one stuck floc of 93). Its factor fills, so
// the floc is solved by conjugate gradients between refactorisations (ClusterFactorization);
// from an epoch boundary a Simulation built from the state, as a resumed run's is, repeats the
// running one's steps bit for bit, on one thread or two.
#include <gtest/gtest.h>

#include <algorithm>

#include "dynamics/friction.h"
#include "dynamics/simulation.h"
#include "io/h5md.h"
#include "io/scene.h"

namespace flocsim {
namespace {

struct Floc {
  Params P;
  State state;
};

Floc load_floc() {
  const auto reader =
      TrajectoryReader::open(std::string(FLOCSIM_TEST_DATA_DIR) + "/fig3a_floc_state.h5");
  const Scene scene = parse_scene(reader.scene_text(), "fig3a_floc_state.h5");
  return {make_params(scene.model), reader.read_state(reader.frames() - 1)};
}

TEST(FlocSolve, TheFlocIsSolvedByIteratingOnAKeptFactor) {
  const Floc floc = load_floc();
  Simulation sim(floc.P, floc.state, 1);
  long solves = 0, factorizations = 0, iterations = 0;
  for (int k = 0; k < ClusterFactorization::kEpochSteps; ++k) {
    sim.step();
    EXPECT_EQ(sim.diagnostics().solver_failures, 0);
    solves += 1 + sim.diagnostics().coulomb_iterations;
    factorizations += sim.diagnostics().factorizations;
    iterations += sim.diagnostics().cg_iterations;
  }
  EXPECT_GE(sim.diagnostics().largest_cluster, 80);
  // One factorisation of the floc per epoch (plus those of the small clusters, one each per
  // solve) instead of one per solve of the floc.
  EXPECT_GT(iterations, 0);
  EXPECT_LT(factorizations, solves);
}

TEST(FlocSolve, StepsRepeatBitForBitFromAnEpochBoundary) {
  const Floc floc = load_floc();
  ASSERT_EQ(floc.state.step % ClusterFactorization::kEpochSteps, 0);
  Simulation running(floc.P, floc.state, 1);
  // One epoch in, so that the running Simulation has kept factors to drop at the boundary.
  for (int k = 0; k < ClusterFactorization::kEpochSteps; ++k) running.step();
  const State boundary = running.state();
  Simulation resumed(floc.P, boundary, 1), resumed_two_threads(floc.P, boundary, 2);
  long iterations = 0;
  for (int k = 0; k < 2 * ClusterFactorization::kEpochSteps + 3; ++k) {
    running.step();
    resumed.step();
    resumed_two_threads.step();
    iterations += running.diagnostics().cg_iterations;
  }
  EXPECT_GT(iterations, 0);
  EXPECT_EQ(running.state().r, resumed.state().r);
  EXPECT_EQ(running.state().r, resumed_two_threads.state().r);
  for (int s = 0; s < running.state().segments(); ++s) {
    EXPECT_EQ(running.state().q[s].coeffs(), resumed.state().q[s].coeffs());
    EXPECT_EQ(running.state().q[s].coeffs(), resumed_two_threads.state().q[s].coeffs());
  }
}

TEST(FlocSolve, NoReversalIsTheDefaultLawAtTheLargerCoefficientStepForStep) {
  // contact.kinetic_law = "no_reversal" at mu_kin > mu_stat keeps stuck every contact that
  // mu_kin |F_N| would hold, so contacts slide only above mu_kin |F_N| and those that do carry
  // mu_kin |F_N|, less than held them. On the floc, made at mu_stat 20, at (10, 20) (hundreds of
  // contacts, about 200 of them held by more than 10 |F_N|) its steps are those of the default
  // law at (mu_kin, mu_kin) = (20, 20), bit for bit, and no released contact ever carries more
  // than held it. Held as a known force instead of by its rows, each of those contacts would
  // slip whenever a later pass released a neighbour, and the trajectories would part.
  const Floc floc = load_floc();
  const auto law = [&](double mu_stat, double mu_kin, KineticLaw kinetic_law) {
    Params P = floc.P;
    P.spec.mu_stat = mu_stat;
    P.spec.mu_kin = mu_kin;
    P.spec.kinetic_law = kinetic_law;
    return P;
  };
  Simulation held(law(10.0, 20.0, KineticLaw::no_reversal), floc.state, 1),
      larger(law(20.0, 20.0, KineticLaw::eq7), floc.state, 1);
  long released = 0, held_above_mu_stat = 0, direction_passes = 0;
  for (int k = 0; k < 20; ++k) {
    held.step();
    larger.step();
    const StepDiagnostics &a = held.diagnostics(), &b = larger.diagnostics();
    EXPECT_EQ(a.kinetic_over_holding, 0);
    // The same re-solves, for the same reasons.
    EXPECT_EQ(a.coulomb_release_passes, b.coulomb_release_passes) << "step " << k;
    EXPECT_EQ(a.coulomb_normal_passes, b.coulomb_normal_passes) << "step " << k;
    EXPECT_EQ(a.coulomb_direction_passes, b.coulomb_direction_passes) << "step " << k;
    EXPECT_EQ(a.coulomb_iterations, a.coulomb_release_passes + a.coulomb_normal_passes +
                                        a.coulomb_direction_passes);
    direction_passes += a.coulomb_direction_passes;
    for (const Contact& c : held.contacts()) {
      released += !c.stuck;
      held_above_mu_stat += c.stuck && c.friction.norm() > 10.0 * std::abs(c.F_N);
    }
  }
  EXPECT_GT(released, 0);             // the bound max(mu_stat, mu_kin) |F_N| acted
  EXPECT_GT(held_above_mu_stat, 20);  // and mu_stat alone would have released these
  EXPECT_GT(direction_passes, 0);     // the sliding contacts' forces were re-aimed
  EXPECT_EQ(held.state().r, larger.state().r);
  for (int s = 0; s < held.state().segments(); ++s)
    EXPECT_EQ(held.state().q[s].coeffs(), larger.state().q[s].coeffs());
}

TEST(FlocSolve, KineticForcesAreReaimedInAtMostTheBoundedPasses) {
  // At (mu_stat, mu_kin) = (20, 20) the floc's solves release contacts after the first re-aims
  // of the sliding ones, so a solve makes more passes than it re-aims in. Only a solve that
  // changed no row re-aims, each re-aim then calls for a pass of its own (or ends the solve),
  // and at most kMaxDirectionPasses do (friction.h). Re-aiming on every release and Newton pass
  // instead (an earlier rule) re-aimed in up to 39 passes of a step here.
  Floc floc = load_floc();
  floc.P.spec.mu_kin = 20.0;
  Simulation sim(floc.P, floc.state, 1);
  int most_reaims = 0, steps_over_the_bound = 0;
  for (int k = 0; k < 20; ++k) {
    sim.step();
    const StepDiagnostics& d = sim.diagnostics();
    EXPECT_LE(d.kinetic_reaiming_passes, kMaxDirectionPasses) << "step " << k;
    EXPECT_LE(d.kinetic_reaiming_passes, d.coulomb_direction_passes + 1) << "step " << k;
    most_reaims = std::max(most_reaims, d.kinetic_reaiming_passes);
    // One cluster solved here (the floc): more passes than the bound on re-aims.
    steps_over_the_bound += d.coulomb_iterations > kMaxDirectionPasses;
  }
  EXPECT_EQ(most_reaims, kMaxDirectionPasses);  // the bound was reached
  EXPECT_GT(steps_over_the_bound, 0);           // and the solve went on past it
}

}  // namespace
}  // namespace flocsim
