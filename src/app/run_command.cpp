// `flocsim run`: the run loop. Frames, checkpoints and the schedule of both are counted in
// steps, so a resumed run takes exactly the steps an uninterrupted one takes.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>
#include <string_view>

#include <fmt/format.h>

#include "app/commands.h"
#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"
#include "io/configuration_file.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "analysis/trajectory_analysis.h"
#include "analysis/trajectory_flocs.h"
#include "metrics/contact_graph.h"
#include "metrics/orientation.h"
#include "metrics/stress.h"
#include "model/fiber_geometry.h"

namespace flocsim::app {

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

// A step that opens a joint this wide, or turns a segment this far, is no longer integrating
// the dynamics (stable steps stay below 1e-4 l and 0.05 rad): stop, keep the checkpoint.
constexpr double kUnstableJointGap = 0.01;    // [l]
constexpr double kUnstableRotation = 0.5;     // [rad per step]

struct Instability {
  std::int64_t step;
  int segment;
  std::string quantity;
};

// NaN/Inf anywhere, a joint opened beyond the bound, or a segment turned too far in one step.
// Joints are closed after every step (Simulation), so the opening the step made is the measure;
// the gap left afterwards is round-off.
std::optional<Instability> check_state(const Params& P, const State& s, const StepDiagnostics& d) {
  if (!(d.max_joint_correction <= kUnstableJointGap * P.l))
    return Instability{s.step, d.max_correction_segment,
                       fmt::format("a joint opened by {:.3g} b in one step (bound {:.3g} b)",
                                   d.max_joint_correction, kUnstableJointGap * P.l)};
  if (!(d.max_rotation_per_step <= kUnstableRotation))
    return Instability{s.step, d.max_rotation_segment,
                       fmt::format("a segment turned {:.3g} rad in one step (bound {})",
                                   d.max_rotation_per_step, kUnstableRotation)};
  for (int i = 0; i < s.segments(); ++i) {
    if (!s.r[i].allFinite()) return Instability{s.step, i, "position is not finite"};
    if (!s.q[i].coeffs().allFinite()) return Instability{s.step, i, "orientation is not finite"};
  }
  return std::nullopt;
}

// Per-frame observables of the current state (after Simulation::evaluate()).
FrameObservables observe(const Simulation& sim) {
  const State& s = sim.state();
  std::vector<SegmentPair> pairs;
  pairs.reserve(sim.contacts().size());
  for (const Contact& c : sim.contacts()) pairs.push_back({c.seg_a, c.seg_b});
  FrameObservables obs;
  obs.contacts_per_fiber = contacts_per_fiber(pairs, SegmentFibers(s), s.fibers());
  const Flocs flocs = find_flocs(s.fibers(), fibers_in_contact(pairs, SegmentFibers(s)));
  obs.floc_id.assign(flocs.floc_of_fiber.begin(), flocs.floc_of_fiber.end());
  obs.stress = particle_stress(sim);
  const Mat3 pp = orientation_tensor(s);
  obs.more["orientation_tensor"] = Array{{3, 3}, std::vector<double>(pp.data(), pp.data() + 9)};
  const StepDiagnostics& d = sim.diagnostics();
  obs.more["stuck_contacts"] = Array{{}, {static_cast<double>(d.stuck)}};
  obs.more["sliding_contacts"] = Array{{}, {static_cast<double>(d.sliding)}};
  obs.more["coulomb_iterations"] = Array{{}, {static_cast<double>(d.coulomb_iterations)}};
  obs.more["normal_floor_binds"] = Array{{}, {static_cast<double>(d.normal_floor_binds)}};
  obs.more["kinetic_over_holding"] = Array{{}, {static_cast<double>(d.kinetic_over_holding)}};
  obs.more["max_approach_per_step"] = Array{{}, {d.max_approach_per_step}};
  obs.more["largest_cluster"] = Array{{}, {static_cast<double>(d.largest_cluster)}};
  obs.more["max_joint_gap"] = Array{{}, {max_joint_gap(sim.params(), s)}};
  return obs;
}

std::int64_t steps_for(double strain, double dt) {
  return std::max<std::int64_t>(1, std::llround(strain / dt));
}

std::string eta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const auto s = static_cast<long>(seconds);
  return s >= 3600 ? fmt::format("{}h{:02}m", s / 3600, (s / 60) % 60)
                   : fmt::format("{}m{:02}s", s / 60, s % 60);
}

}  // namespace

int run_command(const RunOptions& o) {
  Scene scene;
  try {
    scene = load_scene(o.scene, o.overrides);
  } catch (const SceneError& e) {
    fmt::print(stderr, "flocsim: {}\n", e.what());
    return kExitBadInput;
  }
  const std::string out = o.output.empty() ? scene.name + ".h5" : o.output;
  const int threads = o.threads.value_or(scene.run.threads);

  // A trajectory is the result of hours of work: replacing one takes --force.
  if (!o.resume && !o.force && std::filesystem::exists(out)) {
    fmt::print(stderr,
               "flocsim: {} exists; refusing to overwrite it. Continue it with --resume, replace "
               "it with --force, or write elsewhere with -o\n",
               out);
    return kExitBadInput;
  }

  std::optional<TrajectoryWriter> writer;
  State initial;
  double extended_from = 0.0;  // with --resume: run.strain the file was started with
  // Wall time of the steps the file holds, summed over the processes that took them (each
  // checkpoint carries it; the steps since the last checkpoint of a killed process are lost,
  // and so is their time) [s].
  double wall_before = 0.0;
  if (o.resume) {
    if (!std::filesystem::exists(out)) {
      fmt::print(stderr, "flocsim: --resume: {} does not exist\n", out);
      return kExitBadInput;
    }
    // The stored scene is authoritative: the run continues what was started.
    const std::string stored = TrajectoryReader::open(out).scene_text();
    Scene started = parse_scene(stored, out + ":/parameters/scene");
    if (scene.initial.configuration != InitialKind::random) {
      // The configuration fixed N_fib and the box when the run started; the file is not read
      // again (it may have changed or gone).
      const Params begun = make_params(started.model);
      try {
        apply_configuration_size(scene, begun.N_fib, begun.box_side, out + " (being resumed)");
      } catch (const ConfigurationError& e) {
        fmt::print(stderr, "flocsim: --resume: {}\n", e.what());
        return kExitBadInput;
      }
    }
    started.path = scene.path;  // where a scene was read from is not part of the run
    started.text = scene.text;
    started.overrides = scene.overrides;
    // The [render] section only says what to draw when the run ends; it may change on resume.
    started.render = scene.render;
    // So may run.strain: a run resumed with a larger one is extended (the steps do not depend on
    // where the run ends, so the extended run repeats an uninterrupted one to the larger strain,
    // bit for bit where the old end was a checkpoint of that run too).
    extended_from = started.model.strain;
    started.model.strain = scene.model.strain;
    if (format_scene(started) != format_scene(scene)) {
      fmt::print(stderr,
                 "flocsim: --resume: {} (with --set) differs from the scene {} was started with; "
                 "resume with the same scene and overrides\n",
                 o.scene, out);
      return kExitBadInput;
    }
    writer.emplace(TrajectoryWriter::open_append(out));
    const auto cp = writer->checkpoint();
    if (!cp) {
      fmt::print(stderr, "flocsim: --resume: {} holds no checkpoint\n", out);
      return kExitBadInput;
    }
    initial = cp->state;
    if (const auto w = cp->extras.doubles.find(kCheckpointWallSeconds);
        w != cp->extras.doubles.end() && w->second.size() == 1)
      wall_before = w->second.front();
    const std::int64_t steps_asked = steps_for(scene.model.strain, scene.model.dt);
    if (scene.model.strain != extended_from && initial.step >= steps_asked) {
      fmt::print(stderr,
                 "flocsim: --resume: run.strain = {}, but {} is already at strain {:.6g} (its "
                 "checkpoint); to run it further, give a larger run.strain\n",
                 scene.model.strain, out, initial.strain);
      return kExitBadInput;
    }
  }
  if (!o.resume) {
    try {
      // Random, the star or a file; the last two fix N_fib and the box in `scene`.
      initial = resolve_initial_configuration(scene);
    } catch (const ConfigurationError& e) {
      fmt::print(stderr, "flocsim: {}\n", e.what());
      return kExitBadInput;
    } catch (const std::runtime_error& e) {
      fmt::print(stderr, "flocsim: {}: {}\n", o.scene, e.what());
      return kExitBadInput;
    }
  }
  const Params P = make_params(scene.model);
  if (!o.resume) writer.emplace(TrajectoryWriter::create(out, P, format_scene(scene)));
  if (o.resume && scene.model.strain != extended_from) {
    writer->set_run_length(P, format_scene(scene));
    if (!o.quiet)
      fmt::print(stderr, "flocsim run: {} was started to strain {}; run.strain = {} {} it\n", out,
                 extended_from, scene.model.strain,
                 scene.model.strain > extended_from ? "extends" : "shortens");
  }

  Simulation sim(P, std::move(initial), threads);
  const double dt = P.spec.dt;
  const std::int64_t total_steps = steps_for(P.spec.strain, dt);
  const std::int64_t frame_steps = steps_for(scene.run.frame_every, dt);
  const std::int64_t checkpoint_steps = steps_for(scene.run.checkpoint_every, dt);
  if (!o.resume) {
    sim.evaluate();
    writer->append_frame(sim.state(), sim.box(), observe(sim));
    writer->write_checkpoint(sim.state());
    sim.forget_factorizations();
  }

  g_signal.store(0);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // A step still running 20 s after a signal is abandoned: a run reaches the next epoch boundary
  // (at most ClusterFactorization::kEpochSteps steps on) within that even at 0.2 s a step, and
  // schedulers send SIGKILL some 30 s after SIGTERM.
  sim.set_interrupt_flag(&g_signal, 20.0);
  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  if (!o.quiet)
    fmt::print(stderr, "flocsim run {}: {}, box {:.4g} b, dt {}, to strain {}{}\n",
               scene.name, describe_fibers(P), P.box_side, dt, P.spec.strain,
               o.resume ? fmt::format(" (resuming at strain {:.4g})", sim.state().strain) : "");

  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  auto t_print = t_start;
  const std::int64_t first_step = sim.state().step;
  double seconds_writing = 0.0;
  auto wall_extras = [&] {
    CheckpointExtras extras;
    extras.doubles[kCheckpointWallSeconds] = {
        wall_before + std::chrono::duration<double>(clock::now() - t_start).count()};
    return extras;
  };
  // A resumed run logs from the next 5 % on: a line at the resume point would show the rate of
  // its first step and no <n_c> yet.
  int last_logged_percent = static_cast<int>(100 * first_step / total_steps);
  std::optional<double> n_c;  // of the last frame written by this process
  // How to continue the run: the overrides are repeated, since --resume refuses a scene that
  // differs from the stored one.
  auto resume_hint = [&] {
    std::string sets;
    for (const std::string& set : o.overrides) {
      const bool plain = std::all_of(set.begin(), set.end(), [](unsigned char ch) {
        return std::isalnum(ch) || std::string_view("._=+-/,:").find(ch) != std::string_view::npos;
      });
      std::string quoted;  // in single quotes, a ' as '\''
      for (char ch : set) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
      sets += plain ? fmt::format(" --set {}", set) : fmt::format(" --set '{}'", quoted);
    }
    return fmt::format("flocsim run {}{} -o {} --resume", o.scene, sets, out);
  };
  try {
    while (sim.state().step < total_steps) {
      sim.step();
      const std::int64_t step = sim.state().step;
      // Every step: what a step opened or turned is known only for that step.
      if (const auto bad = check_state(P, sim.state(), sim.diagnostics())) {
        if (tty) fmt::print(stderr, "\n");
        // With mu_kin > mu_stat the literal Eq. 7 reverses slips faster than any step follows
        // (README.md, Friction): a smaller step does not help there, the other law does.
        const bool reversing = P.spec.kinetic_law == KineticLaw::eq7 &&
                               P.spec.mu_kin > P.spec.mu_stat;
        const std::string remedy =
            reversing ? fmt::format("with mu_kin = {} > mu_stat = {}, contact.kinetic_law = "
                                    "\"eq7\" reverses slips at thousands of b gammadot, which no "
                                    "time step follows; contact.kinetic_law = \"no_reversal\" "
                                    "holds such contacts instead (README.md, Friction)",
                                    P.spec.mu_kin, P.spec.mu_stat)
                      : std::string("try a smaller run.dt");
        fmt::print(stderr,
                   "flocsim: instability at step {} (strain {:.6g}): fiber {}, segment {}: {}. "
                   "The last good checkpoint is kept in {}; {}.\n",
                   bad->step, sim.state().strain, sim.state().fiber_of(bad->segment), bad->segment,
                   bad->quantity, out, remedy);
        return kExitRunFailure;
      }
      const bool frame = step % frame_steps == 0 || step == total_steps;
      const bool checkpoint = step % checkpoint_steps == 0 || step == total_steps;
      if (frame || checkpoint) {
        const auto t0 = clock::now();
        if (frame) {
          sim.evaluate();
          const FrameObservables obs = observe(sim);
          n_c = obs.contacts_per_fiber;
          writer->append_frame(sim.state(), sim.box(), obs);
        }
        if (checkpoint) {
          writer->write_checkpoint(sim.state(), wall_extras());
          sim.forget_factorizations();
        }
        seconds_writing += std::chrono::duration<double>(clock::now() - t0).count();
      }
      // Stop at the next boundary of the solver's factorisation epochs (at most a few steps on),
      // where the cluster solves restart as a resumed run's do.
      const int sig = g_signal.load();
      if (sig && step % ClusterFactorization::kEpochSteps == 0) {
        writer->write_checkpoint(sim.state(), wall_extras());
        if (tty) fmt::print(stderr, "\n");
        fmt::print(stderr, "flocsim: interrupted at strain {:.6g}; checkpoint written to {}. "
                           "Continue with: {}\n",
                   sim.state().strain, out, resume_hint());
        return 128 + sig;
      }
      if (!o.quiet) {
        const auto now = clock::now();
        const double elapsed = std::chrono::duration<double>(now - t_start).count();
        const double rate = static_cast<double>(step - first_step) / std::max(elapsed, 1e-9);
        const double remaining = static_cast<double>(total_steps - step) / rate;
        const int percent = static_cast<int>(100 * step / total_steps);
        auto n_c_text = [&] { return n_c ? fmt::format("{:.2f}", *n_c) : std::string("-"); };
        if (tty && std::chrono::duration<double>(now - t_print).count() > 0.5) {
          t_print = now;
          fmt::print(stderr, "\r  strain {:8.3f} / {}  {:5.1f}%  {:7.0f} steps/s  ETA {:>7}  <n_c> {}   ",
                     sim.state().strain, P.spec.strain, 100.0 * static_cast<double>(step) / static_cast<double>(total_steps), rate, eta(remaining), n_c_text());
        } else if (!tty && percent / 5 != last_logged_percent / 5) {
          last_logged_percent = percent;
          fmt::print(stderr, "  strain {:.4g} / {} ({}%), {:.0f} steps/s, ETA {}, <n_c> {}\n",
                     sim.state().strain, P.spec.strain, percent, rate, eta(remaining), n_c_text());
        }
      }
    }
  } catch (const StepInterrupted&) {
    // A signal during a long step: the step is abandoned, the state it started from was not
    // checkpointed (a resumed run must restart at an epoch boundary to repeat this one), so the
    // file keeps its last checkpoint.
    if (tty) fmt::print(stderr, "\n");
    const auto cp = writer->checkpoint();
    fmt::print(stderr, "flocsim: interrupted during step {} (strain {:.6g}); {} keeps its "
                       "checkpoint at strain {:.6g}. Continue with: {}\n",
               sim.state().step + 1, sim.state().strain, out, cp ? cp->state.strain : 0.0,
               resume_hint());
    return 128 + g_signal.load();
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const double elapsed = std::chrono::duration<double>(clock::now() - t_start).count();
  if (tty) fmt::print(stderr, "\n");

  AnalysisOptions ao{scene.analysis.from_strain, scene.analysis.bin_width, scene.analysis.g_threshold};
  writer->close();
  const TrajectoryAnalysis a = analyze_trajectory(TrajectoryReader::open(out), ao);
  AnalysisRecord record = to_record(a);
  record.attributes[kRunWallSeconds] = elapsed;  // of this process (a resumed run: since resuming)
  record.attributes[kRunWallSecondsTotal] = wall_before + elapsed;  // of every attempt
  add_floc_tracking(track_trajectory_flocs(TrajectoryReader::open(out)), record);
  write_analysis(out, record);

  const double steps_done = static_cast<double>(sim.state().step - first_step);
  fmt::print("flocsim run {} -> {}\n", scene.name, out);
  fmt::print("  run           {:.0f} steps in {:.1f} s ({:.0f} steps/s, {:.3g} segment-steps/s, "
             "{} thread{}), output {:.1f}% of the time\n",
             steps_done, elapsed, steps_done / std::max(elapsed, 1e-9),
             steps_done * sim.state().segments() / std::max(elapsed, 1e-9), threads,
             threads > 1 ? "s" : "", 100.0 * seconds_writing / std::max(elapsed, 1e-9));
  if (wall_before > 0.0)
    fmt::print("  wall          {:.1f} s in all: {:.1f} s before this resume, {:.1f} s since\n",
               wall_before + elapsed, wall_before, elapsed);
  fmt::print("{}", summary_text(a));

  if (scene.render.snapshots != SnapshotPolicy::none) {
    const std::string dir = scene.render.out_dir.empty()
                                ? std::filesystem::path(out).replace_extension("").string() + "_snapshots"
                                : scene.render.out_dir;
    return render_snapshots(out, std::string(to_string(scene.render.snapshots)), dir,
                            scene.render.width, scene.render.height,
                            std::string(to_string(scene.render.view)),
                            std::string(to_string(scene.render.color)));
  }
  return kExitOk;
}

}  // namespace flocsim::app
