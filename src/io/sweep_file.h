// Sweep files: a base scene, the scene keys to vary and what to report (TOML, toml++).
//
//   name = "mu_stat_map"                 # default: the file's stem
//   scene = "../scenes/quick.toml"       # the base scene, relative to this file
//   [set]                                # overrides applied to every run
//   run.strain = 2
//   [vary]                               # crossed: every combination of the keys below
//   contact.mu_stat = [0, 10, 20]                            # a list
//   fiber.stiffness = { from = 0.01, to = 0.05, count = 3 }  # a range (+ log = true: geometric)
//   run.seed = { from = 1, to = 3 }      # realisations: pooled into one point, not a point axis
//   [[zip]]                              # varied together, element by element; crossed with
//   suspension.fibers = [10, 20]         # [vary] and the other [[zip]] groups
//   suspension.box = [1.5, 2.0]
//   [search]                             # bisection on one key instead of a grid: one search
//   key = "contact.mu_stat"              # for every combination of the keys in [vary] and
//   low = 0                              # [[zip]] (run.seed: realisations of each point)
//   high = 40
//   width = 5                            # stop when high - low < width
//   flocculated = "above"                # the side of the threshold that flocculates
//   verdict = "intact"                   # or: another boolean of the point's analysis, and
//   side = "above"                       #   the side where it is true
//   points_per_round = 1                 # points between the bracket ends per round
//   [report]                             # the plots `flocsim sweep report` draws
//   map = ["contact.mu_stat", "fiber.stiffness"]   # x and y keys: filled = flocculated
//   curve = ["contact.mu_stat", "g_001L"]          # x key and a metric column
//
// A range is {from, to, count} (count values, ends included), {from, to, step}, or, for
// integers, {from, to} (step 1). Every run is the base scene with `--set` overrides, resolved
// and validated by the scene parser exactly as `flocsim run --set ...` would; its id is a hash
// of the resolved scene text, so a run never repeats and a changed run is a new one. A point is
// the set of runs that differ only in run.seed. Every problem throws SweepError naming where
// (file:line), the key, the value and what is wrong.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/scene.h"

namespace flocsim {

// The metric columns of a sweep table, after its varied keys (`flocsim sweep collect`).
inline constexpr const char* kSweepMetrics[] = {
    "g_001L", "g_001L_error", "flocculated", "n_c",       "eta_sp",          "pp_xz",
    "flocs",  "seeds",        "wall_s",      "g_002_02L", "g_002_02L_error", "n_c_fiber_pairs",
    "S_k_min"};

class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One realisation: the base scene with overrides, resolved.
struct SweepRun {
  // text_hash(scene_text). The text holds every key's description (io/scene.cpp), so editing a
  // description gives every run a new id, and a sweep directory then starts all its runs again.
  std::string id;
  std::int64_t seed = 0;               // run.seed
  int threads = 1;                     // run.threads
  std::vector<std::string> overrides;  // "section.key=value", as for `flocsim run --set`
  std::string scene_text;              // the complete resolved scene, what `flocsim run` is given
};

// A point of the sweep: one value of every varied key, all its seeds.
struct SweepPoint {
  std::string id;                                           // hash of the scene without its seed
  std::vector<std::pair<std::string, std::string>> values;  // varied key -> value (TOML text)
  std::vector<SweepRun> runs;                               // one per seed, in seed order
};

struct SweepSearch {
  std::string key;
  double low = 0.0, high = 0.0;  // the bracket to start from
  double width = 0.0;            // stop once high - low < width
  bool integer = false;          // low and high were integers: points are integers too
  // The boolean of a point's analysis (`flocsim analyze --json`) whose change is searched, and
  // whether it holds above the threshold (else below).
  std::string verdict = "flocculated";
  bool true_above = true;
  int points_per_round = 1;
};

struct Sweep {
  std::string name;
  std::string description;
  std::string path;        // the sweep file
  std::string scene_path;  // the base scene, as resolved from the sweep file's folder
  std::string scene_text;  // its text
  std::vector<std::string> set;           // overrides of every run
  std::vector<std::string> varied_keys;   // the point axes, in file order (run.seed not included)
  std::vector<std::int64_t> seeds;        // empty: the scene's own run.seed
  std::optional<SweepSearch> search;
  std::vector<std::string> report_map;    // x, y keys (empty: none)
  std::vector<std::string> report_curve;  // x key, metric (empty: none)
  std::vector<SweepPoint> points;         // the grid (for a search: its first round, low and high)
  // A search: the values of the other varied keys of each of its searches (one empty entry when
  // only the searched key varies), in expansion order.
  std::vector<std::vector<std::pair<std::string, std::string>>> search_combinations;
  std::map<std::string, std::string> key_where;  // "section.key" -> "file:line: [vary]", for messages
};

// Reads and validates a sweep file, expanding and resolving every point of its grid (or the
// two ends of its search bracket).
Sweep load_sweep(const std::string& path);

// A point of `sweep` with the given values of its varied keys (search rounds), resolved and
// validated; throws SweepError naming the key and value the scene rejects.
SweepPoint make_point(const Sweep& sweep, std::vector<std::pair<std::string, std::string>> values);

// 16 hex digits: FNV-1a (64 bit) of the text. Stable across machines and builds.
std::string text_hash(const std::string& text);

// A number as a TOML value: integers without a point, others in the shortest exact form.
std::string toml_number(double value, bool integer);

}  // namespace flocsim
