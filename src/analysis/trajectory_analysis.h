// Structure metrics of a whole trajectory (DESIGN §5): what `flocsim analyze` prints and what
// `flocsim run` ends with. g(r) and <pp> are averaged over the frames of the steady-state window,
// <n_c>(strain) is tested for a plateau over the same window, flocs are those of the last frame.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/h5md.h"
#include "metrics/pair_distribution.h"
#include "metrics/steady_state.h"
#include "model/state.h"

namespace flocsim {

struct AnalysisOptions {
  std::optional<double> from_strain;  // start of the window; unset = last third of the run
  double bin_width = 0.02;            // [L]
  double g_threshold = 3.0;
};

// A mean over the window's frames with the standard error of batch means: the frames split
// into up to 10 consecutive blocks, error = (spread of the block means) / sqrt(blocks), which
// allows for correlation between neighbouring frames that a frame-by-frame error would ignore
// (still a lower bound for a floc frozen over the whole window). NaN where undefined.
struct WindowMean {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
};
WindowMean batch_mean(std::span<const double> per_frame);

// Flocs of one size over the window: how many there are per frame, and the share of all fibers
// they hold.
struct FlocSizeCount {
  int size = 0;                // fibers per floc
  double flocs_per_frame = 0.0;
  double fiber_share = 0.0;    // of the N_fib fibers, averaged over the frames
};

// The contact structure of one frame (every frame of the run, not only the window).
inline constexpr double kLargeFlocShare = 0.1;  // a floc of at least this share of the fibers
struct FlocFrame {
  double strain = 0.0;
  int flocs = 0;               // flocs of two or more fibers
  int large_flocs = 0;         // flocs of at least kLargeFlocShare N_fib fibers
  int largest = 0;             // fibers in the largest floc; 0 without flocs
  bool largest_spans = false;  // the largest floc is joined to its own periodic image
  double n_c_fibers = 0.0;     // distinct other fibers touched, per fiber
  double n_c_segment_pairs = 0.0;  // 2 segment-pair contacts / N_fib
  double elastic_energy = 0.0;     // bending and twisting energy per fiber [eta0 gammadot b^3]
};

// g(r) averaged over this band of r/L (every shell in it, weighted by its ideal-gas count).
inline constexpr double kBandFromOverL = 0.02, kBandToOverL = 0.2;

// One class of a polydisperse run ([classes], model/params.h FiberClass) over the window.
// Contacts count for each fiber they touch, so the fiber-weighted mean of the classes' n_c is
// the run's <n_c>; g counts the pairs of the class's own centres against an ideal gas of its
// own number density (distances in the run's L, the number-mean length).
struct ClassAnalysis {
  int segments = 0;              // N_seg of the class
  int fibers = 0;                // fibers of the class
  double stiffness = 0.0;        // S_eff by the class's own length
  double g_001L = std::numeric_limits<double>::quiet_NaN();  // first bin, pairs in the class
  std::int64_t g_001L_pairs = 0;
  double g_001L_ideal_pairs = 0.0;
  WindowMean g_band;             // over kBandFromOverL..kBandToOverL, pairs in the class
  WindowMean n_c;                // segment-pair contacts per fiber of the class
  WindowMean n_c_fibers;         // distinct other fibers touched per fiber of the class
  WindowMean in_flocs;           // share of the class's fibers in a floc of >= 2 fibers
  WindowMean in_largest;         // share of the class's fibers in the largest floc
  WindowMean share_of_largest;   // share of the largest floc's fibers from the class
};

struct TrajectoryAnalysis {
  int fibers = 0;                 // N_fib
  double box = 0.0;               // zeta = box side / L
  double from_strain = 0.0, to_strain = 0.0;
  int frames = 0;                 // frames in the window
  PairDistribution g;             // g.pairs[0], g.ideal_pairs[0]: what g_001L rests on
  double g_001L = 0.0;            // g(r = 0.01 L): first bin
  bool flocculated = false;       // g_001L >= threshold
  double g_threshold = 3.0;
  double n_c = 0.0;               // <n_c> averaged over the window
  PlateauTest n_c_plateau;        // is <n_c>(strain) steady over the window?
  Mat3 pp = Mat3::Zero();         // <pp> over all segments and window frames
  std::optional<double> eta_sp;   // window mean of sigma_p,xz / (eta0 gammadot), if recorded
  std::vector<int> floc_sizes;    // last frame, descending
  double largest_floc_share = 0.0;
  // The last frame's fibers are all one floc (contact cluster): the star of Fig. 5 intact.
  bool single_floc = false;
  // Percolation (metrics/percolation.h): the share of window frames whose largest floc is
  // connected to its own periodic image, and the axes along which it is in the last frame.
  double largest_floc_spans_share = 0.0;
  std::array<bool, 3> largest_floc_spans{false, false, false};
  // Rearrangement over the window (metrics/pair_distribution.h): the centre pairs closer than
  // 0.1 L in its first frame, and the share of them still that close in its last.
  std::int64_t close_pairs = 0;
  double close_pairs_kept = 0.0;
  double strain_reached = 0.0;
  // Largest distance between two fiber centres (metrics/floc_cohesion.h) in the trajectory's
  // first and last frames [L]: beside the last frame's flocs, how far a floc such as the star of
  // Fig. 5 has come apart.
  double largest_center_distance_first = 0.0, largest_center_distance_last = 0.0;
  // Measures beside the paper's criterion, over the window: g(r) over 0.02-0.2 L, which counts
  // many pairs where g(0.01L) counts a handful; S(k) of the centres at the box's lowest modes
  // (metrics/structure_factor.h; flow, vorticity, gradient); the floc sizes of every window
  // frame; and <n_c> counted two ways from the frames' contacts: segment pairs (DESIGN, the
  // engine's <n_c>: 2 contacts / N_fib) and distinct other fibers (the reading of Meyer and
  // Wahren's "held by at least three other fibers").
  WindowMean g_band;
  std::array<WindowMean, 3> S_lowest;
  std::array<double, 3> S_k_side{};  // |k| s / 2 pi of each mode in the window's last frame
  std::vector<FlocSizeCount> floc_size_distribution;  // by size, ascending
  WindowMean n_c_segment_pairs, n_c_fibers;
  // Elastic energy stored in the fibers' joints per fiber (dynamics/elastic.h) [eta0 gammadot
  // b^3]: what an elastically interlocked floc holds while the shear deforms it.
  WindowMean elastic_energy;
  std::vector<FlocFrame> floc_series;  // every frame of the run
  std::vector<ClassAnalysis> classes;  // a polydisperse run's classes; empty otherwise
  // A run that starts as one floc (`flocsim extract`): the strain of the first frame whose
  // largest floc holds at most half the fibers of the first frame's; unset if none does, or if
  // the first frame has no floc.
  std::optional<double> largest_floc_halved_at;
  // Metrics that do not exist for this run, each with the reason (a single fiber has no centre
  // pairs: g(r) is then empty and g_001L NaN). Empty for the runs of the paper.
  std::vector<std::string> undefined;
};

// The first strain of `series` at which the largest floc holds at most half the fibers it held in
// the first frame (a floc's strength: how long it keeps its fibers); nullopt if it never does or
// the first frame has no floc.
std::optional<double> largest_floc_halved_at(const std::vector<FlocFrame>& series);

TrajectoryAnalysis analyze_trajectory(const TrajectoryReader& reader, const AnalysisOptions& options);

AnalysisRecord to_record(const TrajectoryAnalysis& a);
std::string to_json(const TrajectoryAnalysis& a);
std::string summary_text(const TrajectoryAnalysis& a);

// Independent realisations of one suspension: runs whose /parameters differ only in the seed,
// each analysed over its own window. g(r) is pooled over all their frames (pool_realisations in
// metrics/pair_distribution.h) and the verdict rests on the pooled g(0.01L); <n_c> and eta_sp are
// the means of the runs', the close pairs are summed.
struct PooledAnalysis {
  std::vector<std::string> files;
  std::vector<std::int64_t> seeds;
  std::vector<TrajectoryAnalysis> runs;
  PairDistribution g;             // pooled; g_error is the spread between the runs
  double g_001L = 0.0;
  double g_001L_error = 0.0;      // standard error from the spread between the runs
  bool flocculated = false;
  double g_threshold = 3.0;
  double n_c = 0.0;
  bool steady = false;            // every run's <n_c> is steady over its window
  std::optional<double> eta_sp;   // set when every run recorded the stress
  std::int64_t close_pairs = 0;
  double close_pairs_kept = 0.0;  // kept pairs of all runs over their close pairs
  // Means of the runs' window means, with the standard error from their spread (NaN for one run).
  WindowMean g_band, n_c_fibers;
  std::array<WindowMean, 3> S_lowest;
};

// Pools runs[i], the analysis of files[i] whose /parameters are parameters[i]. Throws
// TrajectoryError naming the files when two differ in a parameter other than "seed", when two
// share a seed (one realisation counted twice), or when the runs' bins or thresholds differ.
PooledAnalysis pool_analyses(std::vector<std::string> files,
                             const std::vector<std::map<std::string, AttributeValue>>& parameters,
                             std::vector<TrajectoryAnalysis> runs);

std::string to_json(const PooledAnalysis& a);
std::string summary_text(const PooledAnalysis& a);

}  // namespace flocsim
