// flocsim: simulate, analyse and draw flocculation in sheared fiber suspensions.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "app/commands.h"
#include "flocsim_version.h"
#include "io/configuration_file.h"
#include "io/h5md.h"
#include "io/scene.h"

int main(int argc, char** argv) {
  using namespace flocsim::app;
  CLI::App cli{
      "flocsim: particle-level simulation of flexible fiber suspensions in simple shear\n"
      "(Switzer & Klingenberg model), H5MD trajectories, floc metrics and headless snapshots."};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", std::string("flocsim ") + FLOCSIM_VERSION);

  RunOptions run;
  auto* run_cmd = cli.add_subcommand(
      "run", "Shear a suspension described by a TOML scene; write an H5MD trajectory, "
             "checkpoints, the floc verdict and snapshots.");
  run_cmd->add_option("scene", run.scene, "Scene file (TOML); see scenes/")->required()
      ->check(CLI::ExistingFile);
  run_cmd->add_option("-o,--output", run.output, "Trajectory file (default: <scene name>.h5)");
  run_cmd->add_option("--set", run.overrides,
                      "Override a scene key, section.key=value (repeatable), e.g. "
                      "--set fiber.stiffness=0.0005");
  run_cmd->add_option("--threads", run.threads, "Worker threads (default: run.threads)")
      ->check(CLI::Range(1, 256));
  run_cmd->add_flag("--resume", run.resume,
                    "Continue the trajectory from its last checkpoint (same final state, bit for "
                    "bit, as an uninterrupted run with the same thread count); with a larger "
                    "--set run.strain=..., extend a finished run");
  run_cmd->add_flag("--force", run.force,
                    "Replace the output file if it exists (without it, run refuses to overwrite)");
  run_cmd->add_flag("-q,--quiet", run.quiet, "No progress line, only errors and the summary");
  run_cmd->footer("Scene keys and their defaults:\n\n" + flocsim::default_scene_text() + "\n" +
                  std::string(flocsim::kConfigurationTextFormat));

  AnalyzeOptions analyze;
  auto* analyze_cmd = cli.add_subcommand(
      "analyze", "Recompute g(r), g(0.01L), the floc verdict, <n_c>, <pp>, eta_sp and flocs of a "
                 "trajectory; write them to its /analysis group. Given several runs of one scene "
                 "that differ only in run.seed, also pool their g(r) and judge the pooled "
                 "g(0.01L).");
  analyze_cmd->add_option("files", analyze.files,
                          "Trajectories (.h5); several = independent realisations to pool")
      ->required()->check(CLI::ExistingFile);
  analyze_cmd->add_option("--from", analyze.from_strain,
                          "Start of the steady-state window [strain] (default: scene's "
                          "analysis.from_strain, else the last third)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            // A strain: finite and >= 0 (nan and negative values are not a window's start).
            double x = 0.0;
            try {
              std::size_t used = 0;
              x = std::stod(text, &used);
              if (used != text.size()) return "expected a number, got " + text;
            } catch (const std::exception&) {
              return "expected a number, got " + text;
            }
            if (!(std::isfinite(x) && x >= 0.0))
              return text + ": out of range; allowed: a strain in [0, run.strain]";
            return {};
          },
          "STRAIN >= 0"));
  analyze_cmd->add_flag("--json", analyze.json,
                        "Print one JSON object instead of the summary (several files: the pooled "
                        "metrics, with each run's object under \"runs\")");

  std::string info_file;
  auto* info_cmd = cli.add_subcommand("info", "Parameters, frames, strain reached, last metrics.");
  info_cmd->add_option("file", info_file, "Trajectory (.h5)")->required()->check(CLI::ExistingFile);

  ExtractOptions extract;
  auto* extract_cmd = cli.add_subcommand(
      "extract",
      "Take one floc of a frame out of its box: its fibers contiguous (one copy of each, "
      "cut open if the floc is joined to its own image), centred alone in a box of its own, "
      "written as configuration text for a scene's initial.file (floc strength: shear it alone "
      "and watch it lose fibers).");
  extract_cmd->add_option("file", extract.file, "Trajectory (.h5)")->required()
      ->check(CLI::ExistingFile);
  extract_cmd->add_option("--frame", extract.frame, "Frame: 0, 1, ... from the first; -1 the last")
      ->capture_default_str();
  extract_cmd->add_option("--floc", extract.floc, "Floc id of the frame: 0 the largest, 1 the next")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  extract_cmd->add_option("--margin", extract.margin,
                          "Free space around the floc on every side [L]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  extract_cmd->add_option("-o,--out", extract.out, "Configuration text file to write")->required();

  RenderCommandOptions render;
  auto* render_cmd = cli.add_subcommand(
      "render", "Draw trajectory frames as PNG images (headless OSMesa), optionally an MP4.");
  render_cmd->add_option("file", render.file, "Trajectory (.h5)")->required()
      ->check(CLI::ExistingFile);
  render_cmd->add_option("--frames", render.frames, "last | all | A:B:S (frame indices)")
      ->capture_default_str();
  render_cmd->add_option("--out", render.out_dir, "Output folder (default: <file stem>_frames)");
  render_cmd->add_option("--size", render.size, "Image size WxH")->capture_default_str();
  render_cmd->add_option("--view", render.view,
                         "iso | flow-gradient | flow-vorticity | panel (the three side by side)")
      ->check(CLI::IsMember({"iso", "flow-gradient", "flow-vorticity", "panel"}))
      ->capture_default_str();
  render_cmd->add_option("--color", render.color,
                         "fiber | floc (a floc keeps its colour while it lives) | single | class "
                         "(a polydisperse run's classes, named in the caption)")
      ->check(CLI::IsMember({"fiber", "floc", "single", "class"}))->capture_default_str();
  render_cmd->add_flag("--images", render.periodic_images,
                       "Also draw periodic images, clipped at the box faces");
  render_cmd->add_flag("--whole-flocs", render.whole_flocs,
                       "Draw each floc whole across the box faces (moved by box images, centred, "
                       "box drawn for reference); a floc joined to its own image stays wrapped "
                       "and the caption says it spans");
  render_cmd->add_flag("--mp4", render.mp4, "Also encode frames.mp4 with ffmpeg");
  render_cmd->add_option("--g-window", render.g_window,
                         "Caption every frame with g(0.01L) and g(0.02-0.2L) of the frames within this "
                         "strain before it (0: only the last frame, with the run's analysed g(0.01L))")
      ->check(CLI::NonNegativeNumber);
  render_cmd->add_option("--threads", render.threads, "llvmpipe rasteriser threads per process")
      ->check(CLI::Range(1, 64))->capture_default_str();
  render_cmd->add_option("--processes", render.processes,
                         "Draw the frames of a sequence side by side in this many processes, each "
                         "with --threads rasteriser threads (default: the cores over --threads; "
                         "the fastest for sequences)")
      ->check(CLI::Range(1, 64));

  SheetOptions sheet;
  auto* sheet_cmd = cli.add_subcommand(
      "sheet", "The last frames of several runs in one labelled grid, like the paper's Fig. 3; or frames of one run (--frames).");
  sheet_cmd->add_option("files", sheet.files, "Trajectories (.h5), in panel order")->required()
      ->check(CLI::ExistingFile);
  sheet_cmd->add_option("--labels", sheet.labels,
                        "Panel labels, one per file: comma-separated or one argument each, so a "
                        "label holds no comma (default: scene names)")
      ->delimiter(',');
  sheet_cmd->add_option("-o,--out", sheet.out, "Output PNG")->capture_default_str();
  sheet_cmd->add_option("--size", sheet.size, "Size of each panel, WxH")->capture_default_str();
  sheet_cmd->add_option("--view", sheet.view,
                        "iso | flow-gradient | flow-vorticity | panel (the three side by side)")
      ->check(CLI::IsMember({"iso", "flow-gradient", "flow-vorticity", "panel"}))
      ->capture_default_str();
  sheet_cmd->add_option("--color", sheet.color, "fiber | floc | single | class")
      ->check(CLI::IsMember({"fiber", "floc", "single", "class"}))->capture_default_str();
  sheet_cmd->add_option("--frames", sheet.frames,
                        "Frames of one trajectory instead of the last of each: comma-separated "
                        "indices or A:B:S ranges, e.g. 0,10,20 or 0:80:10 (labels default to the strain)");
  sheet_cmd->add_option("--g-window", sheet.g_window,
                        "As for render: captions give g over the frames within this strain before each")
      ->check(CLI::NonNegativeNumber);
  sheet_cmd->add_option("--columns", sheet.columns, "Panels per row")->check(CLI::Range(1, 16))
      ->capture_default_str();

  SweepOptions sweep;
  auto* sweep_cmd = add_sweep_command(cli, sweep);

  ReportOptions report;
  auto* report_cmd = cli.add_subcommand(
      "report", "Write a static HTML page for a browser: the frames as an animation coloured by "
                "floc, g(r), <n_c>, floc count and size against strain, the verdict (pooled over "
                "several realisations), parameters and wall time. Needs no network to view.");
  report_cmd->add_option("files", report.files,
                         "Trajectories (.h5); several = independent realisations to pool")
      ->required()->check(CLI::ExistingFile);
  report_cmd->add_option("-o,--out", report.out_dir, "Output folder (index.html and the frames)")
      ->capture_default_str();
  report_cmd->add_option("--from", report.from_strain,
                         "Start of the steady-state window [strain] (default as for analyze)");
  report_cmd->add_option("--size", report.size, "Frame size WxH")->capture_default_str();
  report_cmd->add_option("--max-frames", report.max_frames, "Most frames in the animation")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  report_cmd->add_option("--threads", report.threads, "llvmpipe rasteriser threads")
      ->check(CLI::Range(1, 64))->capture_default_str();

  // A file-size limit (ulimit -f) then makes a write fail with EFBIG, which the writer reports
  // (exit 3, the file kept at its last commit), instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*run_cmd) return run_command(run);
    if (*analyze_cmd) return analyze_command(analyze);
    if (*info_cmd) return info_command(info_file);
    if (*extract_cmd) return extract_command(extract);
    if (*render_cmd) return render_command(render);
    if (*sheet_cmd) return sheet_command(sheet);
    if (*sweep_cmd) return sweep_command(sweep);
    if (*report_cmd) return report_command(report);
  } catch (const flocsim::TrajectoryFormatError& e) {  // a damaged or foreign file: bad input
    fmt::print(stderr, "flocsim: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const flocsim::SceneError& e) {  // the scene stored in a trajectory
    fmt::print(stderr, "flocsim: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flocsim: error: {}\n", e.what());
    return kExitRunFailure;
  }
  return kExitBadInput;
}
