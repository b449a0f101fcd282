// Time per step of the engine (Google Benchmark). Counters: segment-steps per second, the share
// of the step in each stage, contacts and Coulomb re-solves per step, the largest stuck cluster.
//
//   ./build/bench/step_bench --benchmark_counters_tabular=true
#include <map>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/IterativeLinearSolvers>
#include <benchmark/benchmark.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"
#include "io/h5md.h"
#include "io/scene.h"

namespace flocsim {
namespace {

// The Fig. 3(a) fiber: N_seg 5, r_p 75, S_eff 0.05, theta_eq 0.8, phi_eq 0.7, mu_stat 20.
Params fig3a_params(int fibers, double zeta) {
  ModelSpec s;
  s.fibers = fibers;
  s.box = zeta;
  s.dt = 1e-3;  // the Fig. 3 scenes' step (implicit joint torques)
  return make_params(s);
}

// States sheared to `strain` once per process, shared by every benchmark that asks for them.
const State& sheared_state(const Params& P, double strain) {
  static std::map<std::pair<int, double>, State> cache;
  auto key = std::make_pair(P.N_fib * 1000 + static_cast<int>(P.spec.box * 10), strain);
  auto it = cache.find(key);
  if (it == cache.end()) {
    Simulation sim(P, random_suspension(P, 1), 2);
    while (sim.state().strain < strain) sim.step();
    it = cache.emplace(key, sim.state()).first;
  }
  return it->second;
}

// The parameters and the last frame of a trajectory under the source tree.
std::pair<Params, State> saved_state(const std::string& relative_path) {
  const auto reader = TrajectoryReader::open(std::string(FLOCSIM_SOURCE_DIR) + "/" + relative_path);
  const Scene scene = parse_scene(reader.scene_text(), relative_path);
  return {make_params(scene.model), reader.read_state(reader.frames() - 1)};
}

void run_steps(benchmark::State& bm, const Params& P, const State& start, int threads,
               bool iterative = true) {
  Simulation sim(P, start, threads);
  sim.set_iterative_cluster_solves(iterative);
  for (int k = 0; k < 20; ++k) sim.step();  // warm the buffers
  sim.reset_stage_times();
  std::int64_t steps = 0, contacts = 0, iterations = 0, largest = 0, factorizations = 0, cg = 0;
  for (auto _ : bm) {
    sim.step();
    ++steps;
    contacts += sim.diagnostics().contacts;
    iterations += sim.diagnostics().coulomb_iterations;
    factorizations += sim.diagnostics().factorizations;
    cg += sim.diagnostics().cg_iterations;
    largest = std::max<std::int64_t>(largest, sim.diagnostics().largest_cluster);
  }
  const StageTimes& t = sim.stage_times();
  const double total = t.find_contacts + t.loads + t.solve + t.integrate;
  const double n = static_cast<double>(steps);
  bm.counters["seg_steps_per_s"] =
      benchmark::Counter(n * start.segments(), benchmark::Counter::kIsRate);
  bm.counters["search_%"] = 100.0 * t.find_contacts / total;
  bm.counters["loads_%"] = 100.0 * t.loads / total;
  bm.counters["solve_%"] = 100.0 * t.solve / total;
  bm.counters["integrate_%"] = 100.0 * t.integrate / total;
  bm.counters["contacts"] = static_cast<double>(contacts) / n;
  bm.counters["coulomb_iter"] = static_cast<double>(iterations) / n;
  bm.counters["largest_cluster"] = static_cast<double>(largest);
  bm.counters["factor/step"] = static_cast<double>(factorizations) / n;
  bm.counters["cg_iter/step"] = static_cast<double>(cg) / n;
}

// 160 fibers x 5 segments in a box so large (zeta = 6, nL^3 = 0.74) that they hardly touch:
// the cost of the fiber dynamics alone (hydrodynamics, bending, joints, band solves).
void BM_DiluteFibers(benchmark::State& bm) {
  const Params P = fig3a_params(160, 6.0);
  run_steps(bm, P, random_suspension(P, 1), static_cast<int>(bm.range(0)));
}
BENCHMARK(BM_DiluteFibers)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

// The Fig. 3(a) system at 160 fibers: nL^3 = 20, zeta = 2. Early = freshly placed
// (homogeneous); late = after shearing to strain 4 (stuck clusters of tens of fibers).
void BM_Fig3aEarly(benchmark::State& bm) {
  const Params P = fig3a_params(160, 2.0);
  run_steps(bm, P, random_suspension(P, 1), static_cast<int>(bm.range(0)));
}
BENCHMARK(BM_Fig3aEarly)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_Fig3aLate(benchmark::State& bm) {
  const Params P = fig3a_params(160, 2.0);
  run_steps(bm, P, sheared_state(P, 4.0), static_cast<int>(bm.range(0)));
}
BENCHMARK(BM_Fig3aLate)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

// The Fig. 3(a) suspension in a 2 L box at strain 150 (tests/data/fig3a_floc_state.h5): one
// stuck floc of 93 of the 160 fibers, ~3100 rows whose factor fills. Arg(1) as the engine runs
// (conjugate gradients on a factor kept through the epoch), Arg(0) refactorising every solve.
void BM_Fig3aFloc(benchmark::State& bm) {
  static const auto floc = saved_state("tests/data/fig3a_floc_state.h5");
  run_steps(bm, floc.first, floc.second, 1, bm.range(0) != 0);
}
BENCHMARK(BM_Fig3aFloc)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMicrosecond);

// The Fig. 3(a) suspension in a 3 L box (540 fibers) at strain 30 (bench/data/
// fig3a_box3_state.h5, the last frame of `flocsim run scenes/fig3a.toml --set suspension.box=3`):
// the contact network still forming, one cluster of ~440 fibers (~14 800 rows) whose rows change
// every step, so most solves build a new pattern and refactorise.
void BM_Fig3aBox3Forming(benchmark::State& bm) {
  static const auto forming = saved_state("bench/data/fig3a_box3_state.h5");
  run_steps(bm, forming.first, forming.second, 1);
}
BENCHMARK(BM_Fig3aBox3Forming)->UseRealTime()->Unit(benchmark::kMillisecond);

// Cost per step against N_fib at fixed nL^3 = 20 (box grows with N): should be linear.
void BM_ScalingWithFibers(benchmark::State& bm) {
  const int fibers = static_cast<int>(bm.range(0));
  const double zeta = std::cbrt(fibers / 20.0);
  const Params P = fig3a_params(fibers, zeta);
  run_steps(bm, P, random_suspension(P, 1), 1);
  bm.counters["us_per_fiber_step"] =
      benchmark::Counter(static_cast<double>(fibers), benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}
BENCHMARK(BM_ScalingWithFibers)->Arg(80)->Arg(160)->Arg(320)->Arg(640)->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// The cluster solve alone, late in a Fig. 3(a) run (one stuck cluster of ~110 of 160 fibers):
// the whole system (J M J^T + compliances) lambda = b with b = A lambda* for the multipliers
// lambda* of the step, by the sparse LDL^T the engine uses (factorisation included, as in every
// step) and by Jacobi-preconditioned conjugate gradients to a relative residual of 1e-10, from
// zero and warm-started from the previous step's joint multipliers (contact rows are new each
// step and start at zero).
struct LateSystem {
  Eigen::SparseMatrix<double> A;  // lower triangle
  Eigen::SparseMatrix<double> full;
  Eigen::VectorXd b, previous;
  // The step's rows and inputs, for RowSystemSolver itself.
  std::vector<ConstraintRow> rows;
  std::vector<int> ids;
  std::vector<SegmentMobility> M;
  std::vector<Vec6> V;
};

const LateSystem& late_system() {
  static const LateSystem system = [] {
    const Params P = fig3a_params(160, 2.0);
    Simulation sim(P, sheared_state(P, 4.0), 1);
    sim.step();
    const std::vector<double> previous = sim.multipliers();
    const int joint_rows = rows_per_joint(P) * (P.N_seg - 1) * P.N_fib;
    sim.evaluate();
    std::vector<SegmentMobility> M;
    for (const Quat& q : sim.state().q) M.push_back(segment_mobility(P, axis(q)));
    std::vector<int> ids(sim.rows().size());
    for (std::size_t k = 0; k < ids.size(); ++k) ids[k] = static_cast<int>(k);
    LateSystem out;
    Eigen::VectorXd unused;
    RowSystemSolver().assemble(sim.rows(), ids, M, sim.velocities(), out.A, unused);
    out.full = out.A.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd lambda =
        Eigen::Map<const Eigen::VectorXd>(sim.multipliers().data(), static_cast<Eigen::Index>(ids.size()));
    out.b = out.full * lambda;
    out.previous = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(ids.size()));
    for (int k = 0; k < joint_rows; ++k) out.previous[k] = previous[k];
    out.rows = sim.rows();
    out.ids = ids;
    out.M = M;
    out.V = sim.velocities();
    return out;
  }();
  return system;
}

void BM_ClusterSolveLDLT(benchmark::State& bm) {
  const LateSystem& s = late_system();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt;
  for (auto _ : bm) {
    ldlt.compute(s.A);
    Eigen::VectorXd x = ldlt.solve(s.b);
    benchmark::DoNotOptimize(x.data());
  }
  bm.counters["rows"] = static_cast<double>(s.b.size());
}
BENCHMARK(BM_ClusterSolveLDLT)->Unit(benchmark::kMicrosecond);

// The engine's own cluster solve (RowSystemSolver::solve, assembly included) of the same rows:
// Arg(0) a fresh cache each time (fill-reducing order and symbolic factorisation computed every
// solve, as for a cluster whose rows changed), Arg(1) one cache kept with its numeric part
// dropped before each solve (a cluster that kept its rows, at an epoch start: assembly into the
// cached pattern and numeric factorisation only). Between epoch starts the engine solves such a
// cluster by conjugate gradients on the kept factor: BM_Fig3aLate measures that in the step.
void BM_ClusterSolveRows(benchmark::State& bm) {
  const LateSystem& s = late_system();
  const bool reuse = bm.range(0) != 0;
  RowSystemSolver solver;
  ClusterFactorization kept;
  std::vector<double> lambda(s.rows.size());
  std::vector<Vec6> V;
  for (auto _ : bm) {
    V = s.V;
    ClusterFactorization fresh;
    kept.start_epoch();
    if (!solver.solve(s.rows, s.ids, s.M, V, lambda, -1, reuse ? &kept : &fresh))
      bm.SkipWithError("singular");
    benchmark::DoNotOptimize(lambda.data());
  }
  bm.counters["rows"] = static_cast<double>(s.ids.size());
}
BENCHMARK(BM_ClusterSolveRows)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_ClusterSolveCG(benchmark::State& bm) {
  const LateSystem& s = late_system();
  const bool warm = bm.range(0) != 0;
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(1e-10);
  cg.setMaxIterations(100000);
  long iterations = 0, runs = 0;
  for (auto _ : bm) {
    cg.compute(s.full);
    Eigen::VectorXd x;
    if (warm)
      x = cg.solveWithGuess(s.b, s.previous);
    else
      x = cg.solve(s.b);
    benchmark::DoNotOptimize(x.data());
    iterations += cg.iterations();
    ++runs;
  }
  bm.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(runs);
  bm.counters["rows"] = static_cast<double>(s.b.size());
}
BENCHMARK(BM_ClusterSolveCG)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flocsim

BENCHMARK_MAIN();
