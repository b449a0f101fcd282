// Runs a scene end to end in memory (placement, then shearing; no trajectory written) and prints
// what a run costs: strain per wall-second, the share of each stage of the step, what the
// solver did per step, and the peak memory of the process.
//
//   ./build/bench/run_case scenes/fig3a.toml --strain 50 [--set key=value ...] [--threads N]
//   ./build/bench/run_case scenes/fig3a.toml --state tests/data/fig3a_floc_state.h5 --strain 2
//   ./build/bench/run_case SCENE --strain 4 --stick-slip      # also the contacts' slip episodes
//   ./build/bench/run_case SCENE --state STATE.h5 --strain 0.5 --direct  # every solve exact
//   ./build/bench/run_case SCENE --state STATE.h5 --strain 0.01 --per-step  # a line per step
//
// --state starts from the last frame of a trajectory (its own scene, with the --set overrides,
// then sets the model) and shears a further --strain; otherwise the scene's fibers are placed from run.seed and sheared
// from strain 0 to --strain (default: the scene's run.strain).
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dynamics/friction.h"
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
  double release_passes = 0, normal_passes = 0, direction_passes = 0;  // what called the re-solves
  double new_pattern = 0, new_epoch = 0, stale = 0;  // why the factorisations were made
  double relinearized = 0;  // contacts whose repulsion was linearised again (Newton)
  double kinetic_over_holding = 0;  // sliding contacts with mu_kin |F_N| > holding force
  double max_approach = 0;  // [b]
  double substepped = 0;    // steps taken in substeps (run.max_approach)
  double retried = 0;       // steps taken again because they opened a joint
  double max_joint_correction = 0;  // [b]
  double least_gap = std::numeric_limits<double>::infinity();  // of any contact at a step's start [b]
  int largest_cluster = 0;
  void add(const flocsim::StepDiagnostics& d) {
    contacts += d.contacts;
    stuck += d.stuck;
    coulomb += d.coulomb_iterations;
    release_passes += d.coulomb_release_passes;
    normal_passes += d.coulomb_normal_passes;
    direction_passes += d.coulomb_direction_passes;
    factorizations += d.factorizations;
    new_pattern += d.factorizations_new_pattern;
    new_epoch += d.factorizations_new_epoch;
    stale += d.factorizations_stale;
    cg += d.cg_iterations;
    floor_binds += d.normal_floor_binds;
    relinearized += d.normal_relinearized;
    kinetic_over_holding += d.kinetic_over_holding;
    if (d.substeps > 1) substepped += 1;
    if (d.retries > 0) retried += 1;
    max_joint_correction = std::max(max_joint_correction, d.max_joint_correction);
    largest_cluster = std::max(largest_cluster, d.largest_cluster);
    max_approach = std::max(max_approach, d.max_approach_per_step);
  }
};

// Slip episodes of the contacts, followed by segment pair from step to step: how many steps a
// contact slides before it sticks again, and how close to the Coulomb bound its friction is on
// the step it sticks again, |F| / (mu_stat |F_N|). Where an episode's slip relaxes the load that
// released it far below the bound within one step, the step, not the physics, sets how long the
// contact slid (the sliding fraction then grows with dt); a contact that sticks again near the
// bound chatters at it, as the dt -> 0 limit of the release rule does.
class StickSlip {
 public:
  explicit StickSlip(double mu_stat) : mu_stat_(mu_stat) {}

  void add(const std::vector<flocsim::Contact>& contacts, double strain) {
    std::map<std::pair<int, int>, Track> next;
    for (const flocsim::Contact& c : contacts) {
      Track t;
      if (auto it = tracks_.find({c.seg_a, c.seg_b}); it != tracks_.end()) t = it->second;
      ++contact_steps_;
      if (!c.stuck) {
        if (t.sliding_steps == 0) {
          ++episodes_;
          if (t.last_restick >= 0.0) restick_to_release_.push_back(strain - t.last_restick);
        }
        ++t.sliding_steps;
      } else if (t.sliding_steps > 0) {
        ++lengths_[static_cast<std::size_t>(std::min(t.sliding_steps, 4)) - 1];
        const double bound = mu_stat_ * std::abs(c.F_N);
        if (bound > 0.0) restick_ratio_.push_back(c.friction.norm() / bound);
        t.sliding_steps = 0;
        t.last_restick = strain;
      }
      next[{c.seg_a, c.seg_b}] = t;
    }
    tracks_ = std::move(next);
  }

  void print() {
    std::array<double, 4> share{};
    const double ended = static_cast<double>(lengths_[0] + lengths_[1] + lengths_[2] + lengths_[3]);
    for (std::size_t k = 0; k < 4; ++k) share[k] = 100.0 * static_cast<double>(lengths_[k]) / ended;
    fmt::print("  stick-slip    {} slip episodes in {:.4g} contact-steps; of those that ended, "
               "{:.1f} % lasted 1 step, {:.1f} % 2, {:.1f} % 3, {:.1f} % 4 or more\n",
               episodes_, static_cast<double>(contact_steps_), share[0], share[1], share[2],
               share[3]);
    const auto quartiles = [](std::vector<double>& v) {
      if (v.empty()) return std::array<double, 3>{0.0, 0.0, 0.0};
      std::sort(v.begin(), v.end());
      const auto at = [&](double q) {
        return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
      };
      return std::array<double, 3>{at(0.25), at(0.5), at(0.75)};
    };
    const auto r = quartiles(restick_ratio_);
    const auto g = quartiles(restick_to_release_);
    fmt::print("  stick-slip    |F| / (mu_stat |F_N|) on the step a contact sticks again: "
               "quartiles "
               "{:.3f} {:.3f} {:.3f} ({} episodes); strain from sticking again to the next slip: "
               "quartiles {:.3g} {:.3g} {:.3g}\n",
               r[0], r[1], r[2], restick_ratio_.size(), g[0], g[1], g[2]);
  }

 private:
  struct Track {
    int sliding_steps = 0;      // steps of the episode under way
    double last_restick = -1.0;  // strain at which the last episode ended
  };
  double mu_stat_;
  std::map<std::pair<int, int>, Track> tracks_;
  long contact_steps_ = 0, episodes_ = 0;
  std::array<long, 4> lengths_{};  // episodes of 1, 2, 3, >= 4 steps
  std::vector<double> restick_ratio_, restick_to_release_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs a scene in memory and prints its cost: strain per wall-second, the share of "
               "each stage of the step, solver work per step, peak memory."};
  std::string scene_path, state_path;
  std::vector<std::string> overrides;
  std::optional<double> strain;
  int threads = 1;
  bool stick_slip = false;
  bool direct = false;
  bool per_step = false;
  app.add_option("scene", scene_path, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  app.add_option("--strain", strain, "strain to shear (default: the scene's run.strain)")
      ->check(CLI::PositiveNumber);
  app.add_option("--state", state_path, "start from the last frame of this trajectory")
      ->check(CLI::ExistingFile);
  app.add_option("--set", overrides, "override a scene key, section.key=value");
  app.add_option("--threads", threads, "worker threads")->check(CLI::Range(1, 256));
  app.add_flag("--direct", direct,
               "refactorise every cluster solve instead of iterating on a kept factor (the exact "
               "solve the iterative one is measured against)");
  app.add_flag("--per-step", per_step,
               "print each step: its wall time, re-solves by cause, factorisations, CG iterations, "
               "substeps");
  app.add_flag("--stick-slip", stick_slip,
               "also follow the contacts' slip episodes (their lengths, and how near the bound a "
               "contact sticks again)");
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
  if (direct) sim.set_iterative_cluster_solves(false);
  fmt::print("run_case {}: {}, box {:.4g} b, dt {}, strain {:.4g} -> {:.4g} ({} steps), {} "
             "thread{}\n",
             scene.name, describe_fibers(P), P.box_side, P.spec.dt, sim.state().strain,
             sim.state().strain + span, steps, threads, threads > 1 ? "s" : "");
  if (direct) fmt::print("  every cluster solve refactorised (--direct)\n");
  if (state_path.empty()) fmt::print("  placement     {:.2f} s\n", place_seconds);
  std::fflush(stdout);

  Totals totals;
  StickSlip episodes(P.spec.mu_stat);
  const long rebuilds_before = sim.candidate_list_rebuilds();
  const auto t0 = std::chrono::steady_clock::now();
  auto t_step = t0;
  for (std::int64_t k = 1; k <= steps; ++k) {
    sim.step();
    totals.add(sim.diagnostics());
    if (per_step) {
      const auto now = std::chrono::steady_clock::now();
      const flocsim::StepDiagnostics& d = sim.diagnostics();
      fmt::print("  step {:6d}  {:8.1f} ms  contacts {:4d} ({:4d} stuck)  re-solves {:2d} "
                 "(release {:2d}, normal {:2d}, re-aim only {:2d}; re-aiming {})  "
                 "relinearised {:2d}  factorisations {:2d}  CG {:4d}  substeps {:2d}\n",
                 k, 1e3 * std::chrono::duration<double>(now - t_step).count(), d.contacts,
                 d.stuck, d.coulomb_iterations, d.coulomb_release_passes,
                 d.coulomb_normal_passes, d.coulomb_direction_passes, d.kinetic_reaiming_passes,
                 d.normal_relinearized, d.factorizations, d.cg_iterations, d.substeps);
      t_step = now;
    }
    for (const flocsim::Contact& c : sim.contacts()) totals.least_gap = std::min(totals.least_gap, c.h);
    if (stick_slip) episodes.add(sim.contacts(), sim.state().strain);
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
             "{:.4f} repulsions linearised again, {:.3f} kinetic forces over the holding force; "
             "largest cluster {} fibers\n",
             totals.contacts / n, totals.stuck / n, totals.coulomb / n, totals.factorizations / n,
             totals.cg / n, totals.floor_binds / n, totals.relinearized / n,
             totals.kinetic_over_holding / n, totals.largest_cluster);
  fmt::print("  re-solves     {:.2f} a step after a stuck contact was released, {:.2f} after only "
             "normal rows changed (floor, Newton), {:.2f} to re-aim kinetic forces (at most {} a "
             "solve)\n",
             totals.release_passes / n, totals.normal_passes / n, totals.direction_passes / n,
             flocsim::kMaxDirectionPasses);
  fmt::print("  factorised    {:.3f} a step because the rows' pattern had none (a contact came or "
             "went), {:.3f} at a new epoch (every {} steps), {:.3f} because the kept factor no "
             "longer served\n",
             totals.new_pattern / n, totals.new_epoch / n,
             flocsim::ClusterFactorization::kEpochSteps, totals.stale / n);
  fmt::print("  contacts      worst approach in one (sub)step {:.3g} b = {:.3g} h_c; {:g} of {:g} steps "
             "taken in substeps; least gap {:.3g} b (< 0: overlap)\n",
             totals.max_approach, totals.max_approach / P.h_c, totals.substepped, n,
             totals.least_gap);
  fmt::print("  joints        widest opening closed after a (sub)step {:.3g} l; {:g} steps taken again "
             "in substeps for opening one beyond {:g} l\n",
             totals.max_joint_correction / P.l, totals.retried,
             flocsim::Simulation::kRetryJointOpening);
  const long rebuilds = sim.candidate_list_rebuilds() - rebuilds_before;
  fmt::print("  search        candidate list rebuilt {} times, every {:.1f} steps (skin {:.2f} of "
             "the cutoff)\n",
             rebuilds, n / std::max(1.0, static_cast<double>(rebuilds)),
             flocsim::NeighborSearch::kSkinOfCutoff);
  if (stick_slip) episodes.print();
  fmt::print("  peak memory   {:.1f} MiB (resident)\n", peak_rss_mib());
  return 0;
}
