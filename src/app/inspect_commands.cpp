// `flocsim analyze`, `flocsim info` and `flocsim extract`: read a trajectory, recompute or show
// its metrics, take a floc out of it.
#include <cmath>
#include <fstream>
#include <optional>

#include <fmt/format.h>

#include "app/commands.h"
#include "dynamics/neighbor_search.h"
#include "io/configuration_file.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "metrics/floc_unwrap.h"
#include "analysis/trajectory_analysis.h"
#include "analysis/trajectory_flocs.h"

namespace flocsim::app {

namespace {

// `, "floc_tracking": {...}` for one run; for several, a list of them with each run's file.
std::string floc_tracking_json(const std::vector<std::string>& files,
                               const std::vector<TrajectoryFlocs>& flocs, bool pooled) {
  std::string out = ", \"floc_tracking\": ";
  if (pooled) out += "[";
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::string t = to_json(flocs[i].tracking);
    if (pooled) {
      std::string file;  // as a JSON string: quotes, backslashes and control characters escaped
      for (const char ch : files[i]) {
        if (ch == '"' || ch == '\\') file += std::string("\\") + ch;
        else if (static_cast<unsigned char>(ch) < 0x20) file += fmt::format("\\u{:04x}", int(ch));
        else file += ch;
      }
      t.insert(1, fmt::format("\"file\": \"{}\", ", file));
    }
    out += (i ? ", " : "") + t;
  }
  return pooled ? out + "]" : out;
}

}  // namespace

int analyze_command(const AnalyzeOptions& o) {
  std::vector<TrajectoryAnalysis> runs;
  std::vector<std::map<std::string, AttributeValue>> parameters;
  for (const std::string& file : o.files) {
    const TrajectoryReader reader = TrajectoryReader::open(file);
    const Scene scene = parse_scene(reader.scene_text(), file + ":/parameters/scene");
    if (o.from_strain && *o.from_strain > scene.model.strain) {  // >= 0 is checked by main.cpp
      fmt::print(stderr,
                 "flocsim analyze: {}: --from = {}: out of range; allowed: a strain in "
                 "[0, run.strain = {}]\n",
                 file, *o.from_strain, scene.model.strain);
      return kExitBadInput;
    }
    AnalysisOptions ao{o.from_strain ? o.from_strain : scene.analysis.from_strain,
                       scene.analysis.bin_width, scene.analysis.g_threshold};
    try {
      runs.push_back(analyze_trajectory(reader, ao));
    } catch (const TrajectoryError& e) {
      fmt::print(stderr, "flocsim analyze: {}: {}\n", file, e.what());
      return kExitBadInput;
    }
    parameters.push_back(reader.parameters());
  }
  // Runs that cannot be pooled are refused before any file is written.
  std::optional<PooledAnalysis> pooled;
  if (runs.size() > 1) {
    try {
      pooled = pool_analyses(o.files, parameters, std::move(runs));
    } catch (const TrajectoryError& e) {
      fmt::print(stderr, "flocsim analyze: {}\n", e.what());
      return kExitBadInput;
    }
  }
  const std::vector<TrajectoryAnalysis>& analysed = pooled ? pooled->runs : runs;
  std::vector<TrajectoryFlocs> flocs;
  for (const std::string& file : o.files) flocs.push_back(track_trajectory_flocs(TrajectoryReader::open(file)));
  for (std::size_t i = 0; i < analysed.size(); ++i) {
    AnalysisRecord record = to_record(analysed[i]);
    add_floc_tracking(flocs[i], record);
    // The run's wall time is no analysis result: keep what `run` recorded.
    if (const auto before = TrajectoryReader::open(o.files[i]).read_analysis()) {
      for (const char* name : {kRunWallSeconds, kRunWallSecondsTotal}) {
        const auto wall = before->attributes.find(name);
        if (wall != before->attributes.end()) record.attributes.insert(*wall);
      }
    }
    write_analysis(o.files[i], record);
  }
  if (o.json) {
    std::string json = pooled ? to_json(*pooled) : to_json(analysed[0]);
    json.insert(json.rfind('}'), floc_tracking_json(o.files, flocs, pooled.has_value()));
    fmt::print("{}\n", json);
    return kExitOk;
  }
  for (std::size_t i = 0; i < analysed.size(); ++i)
    fmt::print("flocsim analyze {}\n{}", o.files[i], summary_text(analysed[i]));
  if (pooled) fmt::print("pooled\n{}", summary_text(*pooled));
  return kExitOk;
}

int info_command(const std::string& file) {
  const TrajectoryReader reader = TrajectoryReader::open(file);
  const Scene scene = parse_scene(reader.scene_text(), file + ":/parameters/scene");
  fmt::print("{}: scene \"{}\"{}\n", file, scene.name,
             scene.description.empty() ? "" : " — " + scene.description);
  const auto params = reader.parameters();
  for (const auto& [name, value] : params)
    std::visit([&](const auto& v) { fmt::print("  {:<28} {}\n", name, v); }, value);
  // nL^3 of the fibers placed (a scene may give suspension.fibers instead of the concentration).
  const Params P = make_params(scene.model);
  const double nL3 = P.N_fib * std::pow(P.L / P.box_side, 3);
  fmt::print("derived         nL^3 {:.4g}, crowding factor N {:.4g} (= (pi/6) nL^3), b/R_U {:.6g} "
             "(Eq. 9 from theta_eq)\n",
             nL3, crowding_factor(nL3), u_fiber_curvature(P.l, scene.model.theta_eq));
  const std::int64_t n = reader.frames();
  // Every frame and observable is read, so that their checksums and shapes are verified: a
  // damaged file is reported here, not first by the analysis.
  for (std::int64_t k = 0; k + 1 < n; ++k) reader.read_frame(k);
  for (const std::string& name : reader.observable_names()) reader.read_observable(name);
  fmt::print("frames          {} (every frame and observable read, checksums verified)\n", n);
  if (n > 0) {
    const Frame last = reader.read_frame(n - 1);
    fmt::print("strain reached  {:.6g} (step {})\n", last.strain, last.step);
  }
  if (const auto cp = reader.read_checkpoint()) {
    const auto wall = cp->extras.doubles.find(kCheckpointWallSeconds);
    fmt::print("checkpoint      strain {:.6g} (step {}), {} frames{}\n", cp->state.strain,
               cp->state.step, cp->frames,
               wall != cp->extras.doubles.end() && wall->second.size() == 1
                   ? fmt::format(", {:.1f} s of wall time to it", wall->second.front())
                   : std::string());
  }
  if (const auto analysis = reader.read_analysis()) {
    fmt::print("analysis\n");
    for (const auto& [name, value] : analysis->attributes)
      std::visit([&](const auto& v) { fmt::print("  {:<28} {}\n", name, v); }, value);
  } else {
    fmt::print("analysis        none (run `flocsim analyze {}`)\n", file);
  }
  return kExitOk;
}

int extract_command(const ExtractOptions& o) {
  const TrajectoryReader reader = TrajectoryReader::open(o.file);
  const Scene scene = parse_scene(reader.scene_text(), o.file + ":/parameters/scene");
  const Params P = make_params(scene.model);
  const std::int64_t n = reader.frames();
  const std::int64_t k = o.frame < 0 ? n + o.frame : o.frame;
  if (k < 0 || k >= n) {
    fmt::print(stderr,
               "flocsim extract: --frame {}: {} has frames 0 to {} (negative: from the end)\n",
               o.frame, o.file, n - 1);
    return kExitBadInput;
  }
  const State s = reader.read_state(k);
  const LeesEdwardsBox box =
      LeesEdwardsBox::at_strain(reader.box_side(), s.strain, P.spec.shear_rate);
  std::vector<Contact> contacts;
  NeighborSearch(P, 1).find(s, box, contacts);
  ExtractedFloc e;
  try {
    e = extract_floc(s, box, contacts, o.floc, P.l, 1.0, o.margin * P.L);
  } catch (const std::invalid_argument& error) {
    fmt::print(stderr, "flocsim extract: --floc {}: frame {} of {}: {}\n", o.floc, k, o.file,
               error.what());
    return kExitBadInput;
  }
  std::ofstream out(o.out);
  if (out) {
    out << "# flocsim configuration: floc " << o.floc << " (" << e.fibers.size()
        << " fibers) of " << o.file << " frame " << k << " (strain " << s.strain << ")"
        << (e.spanned ? ", cut open: it was joined to its own image" : "") << "\n";
    write_configuration_text(out, e.state, e.box_side);
  }
  if (!out) {
    fmt::print(stderr, "flocsim extract: cannot write {}\n", o.out);
    return kExitRunFailure;
  }
  fmt::print("{}: floc {} of frame {} (strain {:.6g}): {} of {} fibers{}; alone in a box of side "
             "{:.4g} b = {:.3g} L (margin {:g} L); start a run from it with initial.configuration "
             "= \"file\", initial.file = \"{}\" and no suspension.concentration\n",
             o.out, o.floc, k, s.strain, e.fibers.size(), P.N_fib,
             e.spanned ? ", cut open (it was joined to its own image)" : "", e.box_side,
             e.box_side / P.L, o.margin, o.out);
  return kExitOk;
}

}  // namespace flocsim::app
