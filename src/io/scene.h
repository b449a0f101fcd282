// Scene files: TOML (toml++) documents holding every user parameter of a run (DESIGN §3, §6).
//
//   name = "fig3a"                 # top level: name and description of the case
//   description = "..."
//   [fiber]       segments, aspect_ratio, stiffness, stiffness_hard, twist_ratio,
//                 theta_eq, phi_eq, joint, equivalent_aspect_ratio
//   [classes]     fraction, segments, stiffness, theta_eq, phi_eq (polydisperse suspensions)
//   [suspension]  concentration, box, fibers
//   [contact]     mu_stat, mu_kin, repulsion, decay, range, attraction, attraction_decay
//   [run]         dt, strain, flow, frame_every, checkpoint_every, threads, integrator, seed,
//                 drift_beta, max_approach
//   [initial]     configuration, file, frame, star_offset, star_gap
//   [analysis]    from_strain, bin_width, g_threshold
//   [render]      snapshots, view, color, width, height, out_dir
//
// default_scene_text() prints every key with its default and meaning. Integers are accepted
// wherever a number is expected. Overrides "section.key=value" (from `--set`) are parsed as TOML
// values (a bare word is taken as a string) and applied before validation. Every problem throws
// SceneError naming where (file:line, "--set ...", or "default"), the key, the value and what is
// allowed; the model parameters are validated by make_params() and its ParamError is reported at
// the line where the key was written.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "model/params.h"

namespace flocsim {

// [run] keys that steer the run loop; dt, strain, integrator, seed and drift_beta live in
// ModelSpec.
struct RunConfig {
  double frame_every = 1.0;        // strain between trajectory frames
  double checkpoint_every = 10.0;  // strain between checkpoints
  int threads = 1;                 // worker threads
};

// [analysis]: the steady-state window and the floc criterion (DESIGN §5).
struct AnalysisConfig {
  std::optional<double> from_strain;  // start of the averaging window; unset = last third
  double bin_width = 0.02;            // g(r) bin width [L]
  double g_threshold = 3.0;           // flocculated <=> g(0.01 L) >= g_threshold
};

// [initial]: where the first frame comes from. "random": random_suspension() (N_fib from
// [suspension]); "star": the five-fiber star test floc of the paper's Fig. 5 (dynamics/star_floc.h);
// "file": a frame of an H5MD trajectory or a configuration text file (io/configuration_file.h).
// With "star" or "file" the configuration fixes N_fib (and a file the box side):
// resolve_initial_configuration() sets suspension.fibers/box/concentration from it.
enum class InitialKind { random, star, file };

struct InitialConfig {
  InitialKind configuration = InitialKind::random;
  std::string file;          // path, relative to the working directory ("file" only)
  int frame = -1;            // frame of an H5MD file; negative counts from the end (-1: last)
  double star_offset = 0.1;  // distance of each star fiber's axis from the star's centre [L]
  double star_gap = 0.15;    // surface gap h at every crossing of the star [b]
};

enum class SnapshotPolicy { none, last, all };
enum class View { iso, flow_gradient, flow_vorticity };
enum class ColorBy { fiber, floc, single, by_class };

// [render]: PNG snapshots drawn after a run.
struct RenderConfig {
  SnapshotPolicy snapshots = SnapshotPolicy::last;
  View view = View::iso;  // iso: perspective corner; flow-gradient: along -y; ...
  ColorBy color = ColorBy::floc;
  int width = 1024;     // [pixels]
  int height = 1024;    // [pixels]
  std::string out_dir;  // empty = beside the trajectory, named after it
};

struct Scene {
  std::string name;  // defaults to the file's stem
  std::string description;
  std::string path;                    // where it was read from ("" for a string)
  std::string text;                    // the source text, verbatim (overrides not applied)
  std::vector<std::string> overrides;  // "section.key=value", in the order applied
  // Where each key that the file or an override set was set ("file:line", "--set ..."), by
  // "section.key"; keys left at their defaults are absent. N_fib and the box that a configuration
  // fixes (configuration_file.h) are set by it, named by its source.
  std::map<std::string, std::string> where_set;
  ModelSpec model;
  RunConfig run;
  InitialConfig initial;
  AnalysisConfig analysis;
  RenderConfig render;
};

// A scene problem. what() reads "<where>: <key> = <value>: <problem>; allowed: <allowed>".
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string where, std::string key, std::string value, std::string problem,
             std::string allowed);
  const std::string& where() const { return where_; }  // "file:line", "--set k=v", "file (default)"
  const std::string& key() const { return key_; }      // "section.key"
  const std::string& value() const { return value_; }  // as TOML
  const std::string& problem() const { return problem_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string where_, key_, value_, problem_, allowed_;
};

// Reads, overrides and validates a scene file (including make_params()).
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// Same for text already in memory; `source_name` is used in messages in place of a path.
Scene parse_scene(std::string_view text, std::string_view source_name,
                  const std::vector<std::string>& overrides = {});

// The complete scene with every key and a comment per key; parse_scene() of it gives back the
// same parameters. Use it to record a run whose scene had overrides.
std::string format_scene(const Scene& scene);

// Every key with its default value and meaning (for `flocsim run --help`).
std::string default_scene_text();

// Start of the steady-state window [strain]: analysis.from_strain, or the last third of the run.
double analysis_from_strain(const Scene& scene);

std::string_view to_string(SnapshotPolicy p);
std::string_view to_string(View v);
std::string_view to_string(ColorBy c);
std::string_view to_string(JointType j);
std::string_view to_string(Integrator i);
std::string_view to_string(Bending b);
std::string_view to_string(KineticLaw k);
std::string_view to_string(InitialKind k);

}  // namespace flocsim
