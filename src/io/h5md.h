// Trajectories in H5MD 1.1 (https://www.nongnu.org/h5md/), DESIGN §6. Lengths in fiber radii b,
// time in 1/gammadot (= strain): reduced units, so the datasets that generic readers (MDAnalysis)
// interpret carry no `unit` attribute; observables carry theirs.
//
//   /h5md                          attr version = [1, 1]; groups author (name), creator (name,
//                                  version)
//   /particles                     links in creation order: segments first, since readers take
//                                  the first group as "the" particles
//   /particles/segments/
//     position/{step,time,value}   value float64 [frame, segment, 3]: segment centres [b], each
//                                  fiber contiguous with its centre of mass in the box
//     orientation/{step,time,value} value float64 [frame, segment, 4]: unit quaternions (w,x,y,z)
//     fiber_index                  int32 [segment]; a fiber's segments are consecutive, in chain
//                                  order
//     box                          attrs dimension = 3, boundary = periodic x3;
//       edges/{step,time,value}    value float64 [frame, 3, 3]: the Lees–Edwards image lattice,
//                                  rows (side, 0, 0), (0, side, 0), (offset, 0, side) [b]
//                                  (files before it: a dataset edges [3])
//   /particles/fibers/
//     position/{step,time,value}   value float64 [frame, fiber, 3]: fiber centres of mass [b]
//     floc_id/{step,time,value}    int32 [frame, fiber]: contact-cluster id per fiber
//     box                          hard link to /particles/segments/box
//   /observables/
//     lees_edwards_offset/...      float64 [frame]: x shift of the z+ image [b]
//     contacts_per_fiber/...       float64 [frame]: <n_c> = 2 N_contacts / N_fib
//     stress/...                   float64 [frame, 3, 3]: particle stress sigma_p [eta0 gammadot]
//     <name>/...                   any FrameObservables::more entry, float64 [frame, shape...]
//   /parameters                    attr scene (the scene text) and one attribute per parameter
//                                  and derived quantity (parameter_attributes())
//   /analysis                      attributes and datasets given by name (AnalysisRecord)
//   /checkpoint                    the State bit for bit, extras, and every series' length
//
// Damage. Every numeric dataset is chunked with HDF5's Fletcher32 checksum and the file uses the
// HDF5 1.10 formats, which checksum the metadata; the reader checks every extent against the
// bytes stored for it and every shape and attribute against the others before reading, and
// throws TrajectoryFormatError naming the dataset (frames in undamaged chunks stay readable).
//
// Every time series has its own step (int64) and time (float64) datasets, so an observable may
// skip frames. Frame values are chunked one frame per chunk and deflate-compressed.
//
// Crash safety. The file is written through the journaled driver (journaled_file.h): every
// write_checkpoint() and flush() is a commit, and a writer killed at any instant leaves a file
// that the next TrajectoryReader::open or open_append rolls back to its last commit (both do it
// themselves). open_append then truncates every time series to its length at the checkpoint, so
// the resumed run appends exactly where the checkpointed one stood. A plain HDF5 tool (h5dump,
// h5py) reading a crashed file before that rollback may see a damaged file; the journal beside
// it (`<file>.journal`) holds what the rollback needs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "dynamics/box.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The file is not a trajectory that can be read: not HDF5, truncated, a checksum that fails, a
// dataset whose shape disagrees with the others, a checkpoint that does not fit the run. Bad
// input (exit status 2), where a TrajectoryError while writing is a run-time failure (3).
class TrajectoryFormatError : public TrajectoryError {
 public:
  using TrajectoryError::TrajectoryError;
};

// A small array of doubles in row-major order; shape {} is a scalar.
struct Array {
  std::vector<std::size_t> shape;
  std::vector<double> values;
};

using AttributeValue = std::variant<std::int64_t, double, std::string>;

struct NamedValue {
  std::string name;
  AttributeValue value;
  std::string meaning;  // symbol and unit
};

// Every field of `p` (its ModelSpec and each derived quantity), as written to /parameters.
std::vector<NamedValue> parameter_attributes(const Params& p);

// What a frame records besides positions, orientations and the Lees–Edwards offset.
struct FrameObservables {
  std::optional<double> contacts_per_fiber;  // <n_c>
  std::optional<Mat3> stress;                // sigma_p [eta0 gammadot]
  std::vector<std::int32_t> floc_id;         // per fiber; empty = not recorded this frame
  std::map<std::string, Array> more;         // /observables/<name>: one shape per name
};

// Run-loop state stored with a checkpoint (accumulators, random-generator state...).
struct CheckpointExtras {
  std::map<std::string, std::vector<double>> doubles;
  std::map<std::string, std::vector<std::int64_t>> integers;
};

// The extra of `flocsim run`'s checkpoints (one double): the wall time of the steps up to the
// checkpoint, summed over the processes that took them [s]. `run` ends by recording it, with its
// own process's part, in /analysis as kRunWallSecondsTotal; kRunWallSeconds is that last
// process's part alone (since its resume) [s].
inline constexpr const char* kCheckpointWallSeconds = "wall_seconds";
inline constexpr const char* kRunWallSeconds = "run_wall_seconds";
inline constexpr const char* kRunWallSecondsTotal = "run_wall_seconds_total";

struct Checkpoint {
  State state;
  CheckpointExtras extras;
  std::int64_t frames = 0;  // trajectory frames written when it was taken
};

// /analysis: scalars and text as attributes, tables as float64 datasets.
struct AnalysisRecord {
  std::map<std::string, AttributeValue> attributes;
  std::map<std::string, Array> datasets;
};

class TrajectoryWriter {
 public:
  // A new file (an existing one is replaced) with every group of the layout above.
  static TrajectoryWriter create(const std::string& path, const Params& params,
                                 const std::string& scene_text);
  // Continues a file from its checkpoint: rolls back a crash, truncates every time series to
  // its length at the checkpoint. Throws TrajectoryError if the file has no checkpoint.
  static TrajectoryWriter open_append(const std::string& path);

  TrajectoryWriter(TrajectoryWriter&&) noexcept;
  TrajectoryWriter& operator=(TrajectoryWriter&&) noexcept;
  ~TrajectoryWriter();  // closes (a commit)

  void append_frame(const State& state, const LeesEdwardsBox& box,
                    const FrameObservables& observables = {});
  // Stores `state` and `extras` and commits: the point a crash or --resume returns to.
  void write_checkpoint(const State& state, const CheckpointExtras& extras = {});
  // Replaces /analysis and commits.
  void write_analysis(const AnalysisRecord& record);
  // Rewrites /parameters for a run resumed with another run.strain (`flocsim run --resume`
  // extending a run): the scene text and the parameters' attributes; commits.
  void set_run_length(const Params& params, const std::string& scene_text);
  // Commits: frames appended so far survive a crash (open_append still resumes at the checkpoint).
  void flush();
  void close();

  std::int64_t frames() const;
  std::optional<Checkpoint> checkpoint() const;  // the one stored in the file
  const std::string& path() const;

 private:
  struct Impl;
  explicit TrajectoryWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Replaces /analysis of a closed trajectory (for `flocsim analyze`).
void write_analysis(const std::string& path, const AnalysisRecord& record);

struct Frame {
  std::int64_t step = 0;
  double strain = 0.0;
  std::vector<Vec3> r;                // segment centres [b]
  std::vector<Quat> q;                // segment orientations
  LeesEdwardsBox box;                 // side and offset at this frame [b]
  std::vector<std::int32_t> floc_id;  // per fiber; empty if not recorded at this step
};

// One time series read whole: entry i has step[i], time[i] and values [i, value_shape...].
struct Series {
  std::vector<std::int64_t> step;
  std::vector<double> time;
  std::vector<std::size_t> value_shape;
  std::vector<double> values;
};

class TrajectoryReader {
 public:
  // Rolls back an interrupted writer first; throws TrajectoryError if one is still running.
  static TrajectoryReader open(const std::string& path);

  TrajectoryReader(TrajectoryReader&&) noexcept;
  TrajectoryReader& operator=(TrajectoryReader&&) noexcept;
  ~TrajectoryReader();

  std::int64_t frames() const;
  int segments() const;
  int segments_per_fiber() const;  // 0: fibers of different lengths (fiber_lengths())
  const std::vector<int>& fiber_lengths() const;  // segments of each fiber
  int fibers() const;
  double box_side() const;  // [b]
  const std::vector<std::int32_t>& fiber_index() const;

  Frame read_frame(std::int64_t k) const;
  State read_state(std::int64_t k) const;  // frame k as a State (r, q, strain, step)

  std::string scene_text() const;
  std::map<std::string, AttributeValue> parameters() const;  // /parameters without `scene`
  std::vector<std::string> observable_names() const;         // groups under /observables
  Series read_observable(const std::string& name) const;     // /observables/<name>
  Series read_series(const std::string& group_path) const;   // any {step,time,value} group

  std::optional<Checkpoint> read_checkpoint() const;
  std::optional<AnalysisRecord> read_analysis() const;

 private:
  struct Impl;
  explicit TrajectoryReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace flocsim
