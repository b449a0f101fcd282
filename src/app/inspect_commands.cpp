// `flocsim analyze` and `flocsim info`: read a trajectory, recompute or show its metrics.
#include <fmt/format.h>

#include "app/commands.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "io/trajectory_analysis.h"

namespace flocsim::app {

int analyze_command(const AnalyzeOptions& o) {
  std::vector<TrajectoryAnalysis> runs;
  std::vector<std::map<std::string, AttributeValue>> parameters;
  for (const std::string& file : o.files) {
    TrajectoryAnalysis a;
    {
      const TrajectoryReader reader = TrajectoryReader::open(file);
      const Scene scene = parse_scene(reader.scene_text(), file + ":/parameters/scene");
      AnalysisOptions ao{o.from_strain ? o.from_strain : scene.analysis.from_strain,
                         scene.analysis.bin_width, scene.analysis.g_threshold};
      try {
        a = analyze_trajectory(reader, ao);
      } catch (const TrajectoryError& e) {
        fmt::print(stderr, "flocsim analyze: {}: {}\n", file, e.what());
        return kExitBadInput;
      }
      parameters.push_back(reader.parameters());
    }
    write_analysis(file, to_record(a));
    runs.push_back(std::move(a));
  }
  if (runs.size() == 1) {
    if (o.json)
      fmt::print("{}\n", to_json(runs[0]));
    else
      fmt::print("flocsim analyze {}\n{}", o.files[0], summary_text(runs[0]));
    return kExitOk;
  }
  PooledAnalysis pooled;
  try {
    pooled = pool_analyses(o.files, parameters, runs);
  } catch (const TrajectoryError& e) {
    fmt::print(stderr, "flocsim analyze: {}\n", e.what());
    return kExitBadInput;
  }
  if (o.json) {
    fmt::print("{}\n", to_json(pooled));
    return kExitOk;
  }
  for (std::size_t i = 0; i < runs.size(); ++i)
    fmt::print("flocsim analyze {}\n{}", o.files[i], summary_text(runs[i]));
  fmt::print("pooled\n{}", summary_text(pooled));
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
  const std::int64_t n = reader.frames();
  fmt::print("frames          {}\n", n);
  if (n > 0) {
    const Frame last = reader.read_frame(n - 1);
    fmt::print("strain reached  {:.6g} (step {})\n", last.strain, last.step);
  }
  if (const auto cp = reader.read_checkpoint())
    fmt::print("checkpoint      strain {:.6g} (step {}), {} frames\n", cp->state.strain,
               cp->state.step, cp->frames);
  if (const auto analysis = reader.read_analysis()) {
    fmt::print("analysis\n");
    for (const auto& [name, value] : analysis->attributes)
      std::visit([&](const auto& v) { fmt::print("  {:<28} {}\n", name, v); }, value);
  } else {
    fmt::print("analysis        none (run `flocsim analyze {}`)\n", file);
  }
  return kExitOk;
}

}  // namespace flocsim::app
