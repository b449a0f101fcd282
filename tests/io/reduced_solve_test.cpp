// The reduced-coordinate, contact-space cluster solve (ReducedClusterSolver) against the row
// solver (RowSystemSolver, refactorising every solve) on fixed states: both solve the same linear
// problem, so with the same stuck/sliding set they give the same segment velocities and
// multipliers to round-off. Then the reduced path in a running Simulation: bit-identical across
// thread counts and from an epoch boundary (a resume).
#include <algorithm>

#include <gtest/gtest.h>

#include "dynamics/elastic.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/reduced_solver.h"
#include "dynamics/simulation.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "model/fiber_geometry.h"

namespace flocsim {
namespace {

// Measured relative differences (GCC 12, -O3): floc 7e-14 (velocities), 3e-12 (contact
// multipliers), 1.4e-12 (joint multipliers); the fresh suspension, the pair and a lone bent
// fiber 1e-13 or less. The bound is ~100x the largest: round-off of two elimination orders of
// systems whose condition number the stuck rows' 1e-9 compliance sets near 1e9; a formulation
// error would show at O(1). (Two straight fibers lying along each other, with redundant stuck
// contacts, agree to 1e-8 in their multipliers only: their split among the redundant rows is set
// by that compliance alone.)
constexpr double kTolerance = 5e-10;

struct Differences {
  double velocity = 0.0, contact_multiplier = 0.0, joint_multiplier = 0.0;
};

// max |a - b| / max |a| over segments, contact rows and joint rows.
Differences compare(const Simulation& rows, const Simulation& reduced, int joint_rows) {
  Differences d;
  double V_scale = 0.0, contact_scale = 0.0, joint_scale = 0.0;
  for (std::size_t s = 0; s < rows.velocities().size(); ++s) {
    V_scale = std::max(V_scale, rows.velocities()[s].cwiseAbs().maxCoeff());
    d.velocity = std::max(d.velocity,
                          (rows.velocities()[s] - reduced.velocities()[s]).cwiseAbs().maxCoeff());
  }
  for (std::size_t r = 0; r < rows.multipliers().size(); ++r) {
    const double diff = std::abs(rows.multipliers()[r] - reduced.multipliers()[r]);
    const double size = std::abs(rows.multipliers()[r]);
    if (static_cast<int>(r) < joint_rows) {
      joint_scale = std::max(joint_scale, size);
      d.joint_multiplier = std::max(d.joint_multiplier, diff);
    } else {
      contact_scale = std::max(contact_scale, size);
      d.contact_multiplier = std::max(d.contact_multiplier, diff);
    }
  }
  d.velocity /= V_scale;
  d.contact_multiplier /= std::max(contact_scale, 1e-300);
  d.joint_multiplier /= std::max(joint_scale, 1e-300);
  return d;
}

// One evaluation of `state` by each solver; the stuck/sliding decisions must agree.
Differences evaluate_both(const Params& P, const State& state, int min_contacts) {
  Simulation rows(P, state), reduced(P, state);
  rows.set_iterative_cluster_solves(false);
  reduced.set_reduced_cluster_solves(true);
  rows.evaluate();
  reduced.evaluate();
  EXPECT_GE(static_cast<int>(rows.contacts().size()), min_contacts);
  EXPECT_EQ(rows.diagnostics().solver_failures, 0);
  EXPECT_EQ(reduced.diagnostics().solver_failures, 0);
  EXPECT_EQ(rows.diagnostics().stuck, reduced.diagnostics().stuck);
  EXPECT_EQ(rows.diagnostics().coulomb_iterations, reduced.diagnostics().coulomb_iterations);
  for (std::size_t c = 0; c < rows.contacts().size(); ++c)
    EXPECT_EQ(rows.contacts()[c].stuck, reduced.contacts()[c].stuck) << "contact " << c;
  const Differences d = compare(rows, reduced, P.N_fib * rows_per_joint(P) * (P.N_seg - 1));
  EXPECT_LE(d.velocity, kTolerance);
  EXPECT_LE(d.contact_multiplier, kTolerance);
  EXPECT_LE(d.joint_multiplier, kTolerance);
  return d;
}

std::pair<Params, State> load_floc() {
  const auto reader =
      TrajectoryReader::open(std::string(FLOCSIM_TEST_DATA_DIR) + "/fig3a_floc_state.h5");
  const Scene scene = parse_scene(reader.scene_text(), "fig3a_floc_state.h5");
  return {make_params(scene.model), reader.read_state(reader.frames() - 1)};
}

TEST(ReducedSolve, FlocMatchesTheRowSolver) {
  const auto [P, state] = load_floc();
  const Differences d = evaluate_both(P, state, 400);
  RecordProperty("velocity", std::to_string(d.velocity));
  RecordProperty("contact_multiplier", std::to_string(d.contact_multiplier));
  std::printf("floc: velocity %.2e, contact multipliers %.2e, joint multipliers %.2e\n",
              d.velocity, d.contact_multiplier, d.joint_multiplier);
}

TEST(ReducedSolve, FreshSuspensionMatchesTheRowSolver) {
  ModelSpec spec;  // the Fig. 3(a) fiber, 160 fibers in a 2 L box
  spec.fibers = 160;
  spec.box = 2.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  const Differences d = evaluate_both(P, random_suspension(P, 1), 5);
  std::printf("fresh: velocity %.2e, contact multipliers %.2e, joint multipliers %.2e\n",
              d.velocity, d.contact_multiplier, d.joint_multiplier);
}

TEST(ReducedSolve, PairAcrossTheShearedFaceMatchesTheRowSolver) {
  // Two straight fibers crossing at right angles, a along y, b along x, b's z- image 2.1 b
  // below a (gap 0.1 b at the middle segments): the contact crosses the sheared z face and
  // carries the image velocity in its rows' targets.
  ModelSpec spec;
  spec.fibers = 2;
  spec.box = 2.0;
  spec.theta_eq = 0.0;
  spec.phi_eq = 0.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = P.N_seg;
  s.strain = 0.3;
  s.step = 300;
  const auto box = LeesEdwardsBox::at_strain(P.box_side, s.strain, P.spec.shear_rate);
  const Vec3 a(0.3 * P.box_side, 0.5 * P.box_side, 1.0);
  append_equilibrium_fiber(P, a, Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY()), s);
  append_equilibrium_fiber(P, a + Vec3(box.offset, 0.0, P.box_side - 2.1),
                           Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX()), s);
  Simulation probe(P, s);
  probe.evaluate();
  ASSERT_FALSE(probe.contacts().empty());
  for (const Contact& c : probe.contacts()) EXPECT_NE(c.nz, 0);
  const Differences d = evaluate_both(P, s, 1);
  std::printf("pair: velocity %.2e, contact multipliers %.2e, joint multipliers %.2e\n",
              d.velocity, d.contact_multiplier, d.joint_multiplier);
}

TEST(ReducedSolve, LoneBentFiberMatchesTheBandSolve) {
  // No contacts: the reduced solve is the fiber's dense 18 x 18 system against the band
  // Cholesky of its 24 joint and bending rows; a bent fiber (theta_eq 0.8, phi_eq 0.7) turned
  // away from its equilibrium so that the bending loads are not zero.
  ModelSpec spec;
  spec.fibers = 1;
  spec.box = 4.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(P, Vec3::Constant(0.5 * P.box_side), Quat(0.9, 0.1, 0.3, 0.2).normalized(), s);
  for (int i = 0; i < P.N_seg; ++i)  // bend each segment a little more, then close the joints
    s.q[i] = Quat(Eigen::AngleAxisd(0.1 * i, Vec3::UnitY())) * s.q[i];
  for (int i = 1; i < P.N_seg; ++i) s.r[i] = s.r[i - 1] + P.l * (axis(s.q[i - 1]) + axis(s.q[i]));

  std::vector<ConstraintRow> rows;
  append_joint_rows(P, s, 0, P.spec.dt, rows);
  std::vector<SegmentMobility> M;
  std::vector<Vec6> V_free;
  std::vector<Vec3> torque(P.N_seg, Vec3::Zero());
  add_bending_torques(P, s, torque);
  double torque_scale = 0.0;
  for (int i = 0; i < P.N_seg; ++i) {
    M.push_back(segment_mobility(P, axis(s.q[i])));
    Vec6 f = Vec6::Zero();
    f.tail<3>() = torque[i];
    torque_scale = std::max(torque_scale, torque[i].norm());
    V_free.push_back(free_segment_velocity(P, s.r[i], axis(s.q[i])) + apply_mobility(M[i], f));
  }
  ASSERT_GT(torque_scale, 1e-3);
  std::vector<int> ids(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) ids[k] = static_cast<int>(k);
  std::vector<Vec6> V_rows = V_free, V_reduced = V_free;
  std::vector<double> lambda_rows(rows.size()), lambda_reduced(rows.size());
  RowSystemSolver row_solver;
  ReducedClusterSolver reduced_solver;
  const int rpj = rows_per_joint(P);
  ASSERT_TRUE(row_solver.solve(rows, ids, M, V_rows, lambda_rows, 2 * rpj - 1));
  ASSERT_TRUE(reduced_solver.solve(rows, {0}, P.N_seg, rpj, {}, M, V_reduced, lambda_reduced));
  double V_scale = 0.0, V_diff = 0.0, lambda_scale = 0.0, lambda_diff = 0.0;
  for (int i = 0; i < P.N_seg; ++i) {
    V_scale = std::max(V_scale, V_rows[i].cwiseAbs().maxCoeff());
    V_diff = std::max(V_diff, (V_rows[i] - V_reduced[i]).cwiseAbs().maxCoeff());
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    lambda_scale = std::max(lambda_scale, std::abs(lambda_rows[k]));
    lambda_diff = std::max(lambda_diff, std::abs(lambda_rows[k] - lambda_reduced[k]));
  }
  std::printf("lone fiber: velocity %.2e, multipliers %.2e\n", V_diff / V_scale,
              lambda_diff / lambda_scale);
  EXPECT_LE(V_diff, kTolerance * V_scale);
  EXPECT_LE(lambda_diff, kTolerance * lambda_scale);
}


TEST(ReducedSolve, NormalFloorBindsAsOnTheRowSolver) {
  // normal_floor_test's pair: two one-segment rods along y, b beside a along (1, 0, 1)/sqrt(2)
  // with gap 0.05 b, pulled apart by the shear; at gammadot dt = 0.1 the linearised normal force
  // would end the step tensile and the floor releases the row (a dead row in W).
  ModelSpec spec;
  spec.segments = 1;
  spec.aspect_ratio = 30.0;
  spec.fibers = 2;
  spec.box = 3.0;
  spec.mu_stat = 20.0;
  spec.dt = 0.1;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = 1;
  const Vec3 c = Vec3::Constant(0.5 * P.box_side);
  const Quat along_y = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY());
  append_equilibrium_fiber(P, c, along_y, s);
  append_equilibrium_fiber(P, c + 2.05 * Vec3(1.0, 0.0, 1.0).normalized(), along_y, s);
  Simulation reduced(P, s);
  reduced.set_reduced_cluster_solves(true);
  reduced.evaluate();
  ASSERT_EQ(reduced.contacts().size(), 1u);
  EXPECT_EQ(reduced.diagnostics().normal_floor_binds, 1);
  EXPECT_EQ(reduced.contacts()[0].F_N, 0.0);
  EXPECT_FALSE(reduced.contacts()[0].stuck);
  evaluate_both(P, s, 1);
}

TEST(ReducedSolve, RunsBitForBitAcrossThreadCountsAndFromAnEpochBoundary) {
  auto [P, state] = load_floc();
  P.spec.solver = ClusterSolver::reduced;
  ASSERT_EQ(state.step % ClusterFactorization::kEpochSteps, 0);
  Simulation running(P, state, 1);
  for (int k = 0; k < ClusterFactorization::kEpochSteps; ++k) running.step();
  const State boundary = running.state();
  Simulation resumed(P, boundary, 1), resumed_two_threads(P, boundary, 2);
  long iterations = 0, resolves = 0;
  for (int k = 0; k < ClusterFactorization::kEpochSteps + 5; ++k) {
    running.step();
    resumed.step();
    resumed_two_threads.step();
    const StepDiagnostics& d = running.diagnostics();
    EXPECT_EQ(d.solver_failures, 0);
    iterations += d.cg_iterations;
    resolves += d.coulomb_iterations;
    // The Coulomb law holds on every contact still stuck, and the normal force is not tensile.
    for (const Contact& c : running.contacts()) {
      EXPECT_GE(c.F_N, 0.0);
      if (c.stuck) {
        EXPECT_LE(c.friction.norm(), P.spec.mu_stat * std::abs(c.F_N) * (1.0 + 1e-12));
      }
    }
  }
  EXPECT_GT(iterations, 0);  // conjugate gradients on a kept factor of W ...
  EXPECT_GT(resolves, 0);    // ... and re-solves that keep W were taken
  EXPECT_EQ(running.state().r, resumed.state().r);
  EXPECT_EQ(running.state().r, resumed_two_threads.state().r);
  for (int s = 0; s < running.state().segments(); ++s) {
    EXPECT_EQ(running.state().q[s].coeffs(), resumed.state().q[s].coeffs());
    EXPECT_EQ(running.state().q[s].coeffs(), resumed_two_threads.state().q[s].coeffs());
  }
}

TEST(ReducedSolve, SceneKeyChoosesTheSolver) {
  EXPECT_EQ(parse_scene("[run]\nsolver = \"reduced\"\n", "test").model.solver,
            ClusterSolver::reduced);
  EXPECT_EQ(parse_scene("", "test").model.solver, ClusterSolver::rows);  // the default
  try {
    parse_scene("[run]\nsolver = \"dense\"\n", "test");
    FAIL() << "run.solver = \"dense\" accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("solver"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reduced"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flocsim
