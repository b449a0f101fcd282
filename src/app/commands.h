// The subcommands of the flocsim command line. Each returns the process exit status:
// 0 success, 2 bad usage or input, 3 run-time failure (instability), 128 + signal if interrupted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace flocsim::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitRunFailure = 3;

struct RunOptions {
  std::string scene;
  std::string output;  // empty = <scene name>.h5
  std::vector<std::string> overrides;
  std::optional<int> threads;
  bool resume = false;
  bool force = false;  // replace an existing output file
  bool quiet = false;
};
int run_command(const RunOptions& options);

struct AnalyzeOptions {
  std::vector<std::string> files;  // several: realisations of one suspension, g(r) pooled
  std::optional<double> from_strain;
  bool json = false;
};
int analyze_command(const AnalyzeOptions& options);

int info_command(const std::string& file);

// `flocsim extract`: one floc of a frame, alone in a box of its own, as configuration text that
// a scene's initial.file starts a run from (metrics/floc_unwrap.h: extract_floc).
struct ExtractOptions {
  std::string file;
  std::int64_t frame = -1;  // negative: from the end
  int floc = 0;             // find_flocs() id: 0 = the largest
  double margin = 1.0;      // free space around the floc on every side [L]
  std::string out;
};
int extract_command(const ExtractOptions& options);

struct RenderCommandOptions {
  std::string file;
  std::string frames = "last";  // last | all | A:B:S
  std::string out_dir;          // empty = <file stem>_frames
  std::string size = "1024x1024";
  std::string view = "iso";
  std::string color = "fiber";
  bool periodic_images = false;
  bool whole_flocs = false;  // each floc drawn contiguous, moved by box images
  bool mp4 = false;
  int threads = 1;
  int processes = 0;      // frames drawn side by side in this many processes; 0: one per core
  double g_window = 0.0;  // > 0: captions give g over the trailing window of this strain
};
int render_command(const RenderCommandOptions& options);

struct SheetOptions {
  std::vector<std::string> files;
  std::vector<std::string> labels;  // empty = scene names
  std::string out = "sheet.png";
  std::string size = "600x600";     // of each panel
  std::string view = "iso";
  std::string color = "single";
  int columns = 2;
  int threads = 1;
  std::string frames;     // empty: the last frame of each file; else frames of one file
  double g_window = 0.0;  // as RenderCommandOptions::g_window
};
// The last frame of several runs in one labelled grid, like the paper's Fig. 3 (a)–(d); or
// several frames of one run (a floc forming).
int sheet_command(const SheetOptions& options);

// `flocsim sweep expand|run|collect|report` (sweep_command.cpp).
struct SweepOptions {
  std::string action;  // the subcommand given
  std::string sweep;   // sweep file
  std::string dir;     // sweep directory
  int cores = 1;
  bool slurm = false;
  std::string profile;   // Snakemake profile for --slurm; empty = workflow/profiles/slurm
  std::optional<int> jobs;
  std::string workflow;  // Snakefile; empty = workflow/Snakefile of the source tree
  bool allow_mixed_versions = false;
  bool partial = false;  // collect: leave out the points not analysed yet
  bool interim = false;  // status: analyse the half-way runs' trajectories so far
  std::vector<std::string> snakemake_args;  // passed on to snakemake
  bool json = false;
  std::string map, curve, report_json;  // report: "X,Y", "X,METRIC"
};
CLI::App* add_sweep_command(CLI::App& cli, SweepOptions& options);
int sweep_command(const SweepOptions& options);

struct ReportOptions {
  std::vector<std::string> files;  // several: realisations of one suspension, verdict pooled
  std::string out_dir = "report";
  std::optional<double> from_strain;
  std::string size = "480x480";  // of each frame
  int max_frames = 60;           // frames in the animation, evenly spaced, the last included
  int threads = 1;
};
// A self-contained static HTML page (DIR/index.html, frames beside it) for a browser.
int report_command(const ReportOptions& options);

// Snapshots a finished run asks for in its [render] section (frames "last" or "all").
int render_snapshots(const std::string& file, const std::string& frames, const std::string& out_dir,
                     int width, int height, const std::string& view, const std::string& color);

}  // namespace flocsim::app
