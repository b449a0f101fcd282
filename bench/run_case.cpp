// Runs a scene end to end in memory (placement, then shearing; no trajectory written) and prints
// what a run costs: strain per wall-second, the share of each stage of the step, what the
// solver did per step, and the peak memory of the process.
//
//   ./build/bench/run_case scenes/fig3a.toml --strain 50 [--set key=value ...] [--threads N]
//   ./build/bench/run_case scenes/fig3a.toml --state tests/data/fig3a_floc_state.h5 --strain 2
//
// --state starts from the last frame of a trajectory (its own scene, with the --set overrides,
// then sets the model) and shears a further --strain; otherwise the scene's fibers are placed from run.seed and sheared
// from strain 0 to --strain (default: the scene's run.strain).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/neighbor_search.h"
#include "dynamics/simulation.h"
#include "io/h5md.h"
#include "io/scene.h"

namespace {

using flocsim::Simulation;

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

struct Totals {
  double contacts = 0, stuck = 0, coulomb = 0, factorizations = 0, cg = 0, floor_binds = 0;
  double kinetic_over_holding = 0;  // sliding contacts with mu_kin |F_N| > holding force
  double max_approach = 0;  // [b]
  double substepped = 0;    // steps taken in substeps (run.max_approach)
  double retried = 0;       // steps taken again because they opened a joint
  double max_joint_correction = 0;  // [b]
  int largest_cluster = 0;
  void add(const flocsim::StepDiagnostics& d) {
    contacts += d.contacts;
    stuck += d.stuck;
    coulomb += d.coulomb_iterations;
    factorizations += d.factorizations;
    cg += d.cg_iterations;
    floor_binds += d.normal_floor_binds;
    kinetic_over_holding += d.kinetic_over_holding;
    if (d.substeps > 1) substepped += 1;
    if (d.retries > 0) retried += 1;
    max_joint_correction = std::max(max_joint_correction, d.max_joint_correction);
    largest_cluster = std::max(largest_cluster, d.largest_cluster);
    max_approach = std::max(max_approach, d.max_approach_per_step);
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs a scene in memory and prints its cost: strain per wall-second, the share of "
               "each stage of the step, solver work per step, peak memory."};
  std::string scene_path, state_path;
  std::vector<std::string> overrides;
  std::optional<double> strain;
  int threads = 1;
  app.add_option("scene", scene_path, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  app.add_option("--strain", strain, "strain to shear (default: the scene's run.strain)")
      ->check(CLI::PositiveNumber);
  app.add_option("--state", state_path, "start from the last frame of this trajectory")
      ->check(CLI::ExistingFile);
  app.add_option("--set", overrides, "override a scene key, section.key=value");
  app.add_option("--threads", threads, "worker threads")->check(CLI::Range(1, 256));
  CLI11_PARSE(app, argc, argv);

  flocsim::Scene scene;
  flocsim::State start;
  try {
    if (state_path.empty()) {
      scene = flocsim::load_scene(scene_path, overrides);
    } else {
      const auto reader = flocsim::TrajectoryReader::open(state_path);
      scene = flocsim::parse_scene(reader.scene_text(), state_path + ":/parameters/scene",
                                    overrides);
      start = reader.read_state(reader.frames() - 1);
      // The engine forms strain = step dt: with another run.dt the step count is rebased so
      // that the sheared box stays where the trajectory left it (rounded to a whole step).
      start.step = std::llround(start.strain / scene.model.dt);
      start.strain = static_cast<double>(start.step) * scene.model.dt;
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "run_case: {}\n", e.what());
    return 2;
  }
  const flocsim::Params P = flocsim::make_params(scene.model);
  const auto t_place = std::chrono::steady_clock::now();
  if (state_path.empty()) start = flocsim::random_suspension(P, scene.model.seed);
  const double place_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_place).count();
  const double span = strain.value_or(P.spec.strain);
  const std::int64_t steps = std::max<std::int64_t>(1, std::llround(span / P.spec.dt));

  Simulation sim(P, std::move(start), threads);
  fmt::print("run_case {}: {} fibers x {} segments, box {:.4g} b, dt {}, strain {:.4g} -> {:.4g} "
             "({} steps), {} thread{}\n",
             scene.name, P.N_fib, P.N_seg, P.box_side, P.spec.dt, sim.state().strain,
             sim.state().strain + span, steps, threads, threads > 1 ? "s" : "");
  if (state_path.empty()) fmt::print("  placement     {:.2f} s\n", place_seconds);
  std::fflush(stdout);

  Totals totals;
  const long rebuilds_before = sim.candidate_list_rebuilds();
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 1; k <= steps; ++k) {
    sim.step();
    totals.add(sim.diagnostics());
    if (k % std::max<std::int64_t>(1, steps / 10) == 0 && k < steps) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      fmt::print("  strain {:8.3f}  {:6.1f} s  {:.3g} strain/s  largest cluster {}\n",
                 sim.state().strain, wall, static_cast<double>(k) * P.spec.dt / wall,
                 sim.diagnostics().largest_cluster);
      std::fflush(stdout);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const flocsim::StageTimes t = sim.stage_times();
  const double staged = t.find_contacts + t.loads + t.solve + t.integrate;
  const double n = static_cast<double>(steps);
  auto share = [&](double seconds) { return 100.0 * seconds / staged; };
  fmt::print("  wall          {:.2f} s, {:.4g} strain per wall-second, {:.0f} steps/s, "
             "{:.3g} segment-steps/s\n",
             wall, span / wall, n / wall, n * sim.state().segments() / wall);
  fmt::print("  stages        search {:.1f} %, loads {:.1f} %, solve {:.1f} %, integrate {:.1f} %\n",
             share(t.find_contacts), share(t.loads), share(t.solve), share(t.integrate));
  fmt::print("  in the solve  sparse pattern {:.1f} %, assembly {:.1f} %, factorisation {:.1f} %, "
             "triangular solves and CG {:.1f} %; Coulomb re-solves {:.1f} % (of the step, "
             "thread-seconds)\n",
             share(t.sparse.pattern), share(t.sparse.assembly), share(t.sparse.factorization),
             share(t.sparse.iteration), share(t.coulomb_resolves));
  fmt::print("  per step      {:.1f} contacts ({:.1f} stuck), {:.2f} Coulomb re-solves, "
             "{:.2f} factorisations, {:.1f} CG iterations, {:.3f} normal-floor binds, "
             "{:.3f} kinetic forces over the holding force; largest cluster {} fibers\n",
             totals.contacts / n, totals.stuck / n, totals.coulomb / n, totals.factorizations / n,
             totals.cg / n, totals.floor_binds / n, totals.kinetic_over_holding / n,
             totals.largest_cluster);
  fmt::print("  contacts      worst approach in one (sub)step {:.3g} b = {:.3g} h_c; {:g} of {:g} steps "
             "taken in substeps\n",
             totals.max_approach, totals.max_approach / P.h_c, totals.substepped, n);
  fmt::print("  joints        widest opening closed after a (sub)step {:.3g} l; {:g} steps taken again "
             "in substeps for opening one beyond {:g} l\n",
             totals.max_joint_correction / P.l, totals.retried,
             flocsim::Simulation::kRetryJointOpening);
  const long rebuilds = sim.candidate_list_rebuilds() - rebuilds_before;
  fmt::print("  search        candidate list rebuilt {} times, every {:.1f} steps (skin {:.2f} of "
             "the cutoff)\n",
             rebuilds, n / std::max(1.0, static_cast<double>(rebuilds)),
             flocsim::NeighborSearch::kSkinOfCutoff);
  fmt::print("  peak memory   {:.1f} MiB (resident)\n", peak_rss_mib());
  return 0;
}
