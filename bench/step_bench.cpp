// Time per step of the engine (Google Benchmark). Counters: segment-steps per second, the share
// of the step in each stage, contacts and Coulomb re-solves per step, the largest stuck cluster.
//
//   ./build/bench/step_bench --benchmark_counters_tabular=true
#include <map>
#include <memory>

#include <benchmark/benchmark.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"

namespace flocsim {
namespace {

// The Fig. 3(a) fiber: N_seg 5, r_p 75, S_eff 0.05, theta_eq 0.8, phi_eq 0.7, mu_stat 20.
Params fig3a_params(int fibers, double zeta) {
  ModelSpec s;
  s.fibers = fibers;
  s.box = zeta;
  s.dt = 2e-4;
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

void run_steps(benchmark::State& bm, const Params& P, const State& start, int threads) {
  Simulation sim(P, start, threads);
  for (int k = 0; k < 20; ++k) sim.step();  // warm the buffers
  sim.reset_stage_times();
  std::int64_t steps = 0, contacts = 0, iterations = 0, largest = 0;
  for (auto _ : bm) {
    sim.step();
    ++steps;
    contacts += sim.diagnostics().contacts;
    iterations += sim.diagnostics().coulomb_iterations;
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

}  // namespace
}  // namespace flocsim

BENCHMARK_MAIN();
