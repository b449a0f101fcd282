#include "analysis/trajectory_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string_view>
#include <variant>

#include <fmt/format.h>

#include "dynamics/elastic.h"
#include "dynamics/neighbor_search.h"
#include "io/scene.h"
#include "metrics/contact_graph.h"
#include "metrics/floc_cohesion.h"
#include "metrics/orientation.h"
#include "metrics/percolation.h"
#include "metrics/structure_factor.h"

namespace flocsim {

namespace {

double attribute_double(const std::map<std::string, AttributeValue>& attrs, const std::string& key) {
  const auto it = attrs.find(key);
  if (it == attrs.end()) throw TrajectoryError("/parameters has no attribute " + key);
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  throw TrajectoryError("/parameters/" + key + " is not a number");
}

// "x z" for a floc connected to its images along x and z; "none".
std::string axes_text(const std::array<bool, 3>& spans) {
  std::string s;
  for (int k = 0; k < 3; ++k)
    if (spans[k]) s += std::string(s.empty() ? "" : " ") + "xyz"[k];
  return s.empty() ? "none" : s;
}

// A window that keeps most of its close pairs, of at least this many, is mostly one arrangement.
// Over strain 1000-1500 the homogeneous Fig. 3(b)-(d) runs keep none, the frozen Fig. 3(a) slab
// 83 % (gallery/README.md).
constexpr double kFrozenShare = 0.5;
constexpr std::int64_t kFewestClosePairs = 10;

std::string value_text(const AttributeValue& v) {
  return std::visit([](const auto& x) { return fmt::format("{}", x); }, v);
}

std::string json_number(double v) {
  return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string("null");
}

// A JSON string literal: quotes, backslashes and control characters escaped.
std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\')
      out += {'\\', c};
    else if (static_cast<unsigned char>(c) < 0x20)
      out += fmt::format("\\u{:04x}", static_cast<unsigned char>(c));
    else
      out += c;
  }
  return out + "\"";
}

// [[r/L, g, g_error], ...]
std::string json_g_r(const PairDistribution& g) {
  std::string out = "[";
  for (std::size_t k = 0; k < g.g.size(); ++k)
    out += fmt::format("{}[{}, {}, {}]", k ? ", " : "", json_number(g.r_over_L[k]),
                       json_number(g.g[k]), json_number(g.g_error[k]));
  return out + "]";
}

// The counts behind g(0.01L); 0 and NaN when g(r) is undefined (fewer than two fibers).
std::int64_t first_bin_pairs(const PairDistribution& g) {
  return g.pairs.empty() ? 0 : g.pairs.front();
}
double first_bin_ideal_pairs(const PairDistribution& g) {
  return g.ideal_pairs.empty() ? std::numeric_limits<double>::quiet_NaN() : g.ideal_pairs.front();
}

constexpr const char* kModeNames[3] = {"flow", "vorticity", "gradient"};

// {"mean": m, "error": e}
std::string json_mean(const WindowMean& m) {
  return fmt::format("{{\"mean\": {}, \"error\": {}}}", json_number(m.mean),
                     json_number(m.error));
}

std::string json_structure_factor(const std::array<WindowMean, 3>& S,
                                  const std::array<double, 3>* k_side) {
  std::string out = "[";
  for (int m = 0; m < 3; ++m)
    out += fmt::format("{}{{\"mode\": \"{}\", {}\"S\": {}, \"error\": {}}}", m ? ", " : "",
                       kModeNames[m],
                       k_side ? fmt::format("\"k_side\": {}, ", json_number((*k_side)[m])) : "",
                       json_number(S[m].mean), json_number(S[m].error));
  return out + "]";
}

std::string joined(const std::vector<std::string>& lines, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) out += (i ? separator : "") + lines[i];
  return out;
}

}  // namespace

// The analysis follows the paper's Sec. 3.1: (1) a steady-state window of the strain, (2) g(r)
// of the fiber centres of mass over it and the verdict on g(0.01L), (3) <n_c>(gamma) and whether
// it has plateaued, then what the paper reads beside them: (4) flocs, their percolation and how
// long close pairs last, (5) the orientation tensor <pp> and the specific viscosity eta_sp.
namespace {

struct WindowFrames {
  std::vector<Frame> frames;   // every frame of the run
  std::vector<double> strain;  // per frame
  FrameWindow window;
};

// (1) The steady-state window: from `from_strain`, else the last third of the strain reached.
WindowFrames read_window(const TrajectoryReader& reader, const AnalysisOptions& options) {
  const std::int64_t n = reader.frames();
  if (n < 1) throw TrajectoryError("the trajectory has no frames");
  WindowFrames w;
  w.frames.reserve(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) {
    w.frames.push_back(reader.read_frame(k));
    w.strain.push_back(w.frames.back().strain);
  }
  w.window = options.from_strain ? steady_state_window(w.strain, *options.from_strain)
                                 : steady_state_window(w.strain);
  if (w.window.empty())
    throw TrajectoryError(fmt::format(
        "no frames in the analysis window from strain {} (the run reached {})",
        options.from_strain.value_or(0.0), w.strain.back()));
  return w;
}

// The per-class measures of a polydisperse run, frame by frame (inactive for one class).
class ClassFrames {
 public:
  ClassFrames(const Params& P, double box_side, double L, double bin_width)
      : P_(P), L_(L), frames_(P.polydisperse() ? P.classes.size() : 0) {
    for (std::size_t k = 0; k < frames_.size(); ++k)
      if (P.classes[k].count >= 2) frames_[k].g.emplace(box_side, L, bin_width);
  }
  bool active() const { return !frames_.empty(); }

  // `touching`: fibers_in_contact() of the frame's `pairs`.
  void add_frame(const State& s, const LeesEdwardsBox& box, const std::vector<Vec3>& centres,
                 const std::vector<SegmentPair>& pairs, const std::vector<FiberPair>& touching,
                 const std::vector<int>& floc_of_fiber) {
    const int nf = s.fibers();
    std::vector<int> contacts(nf, 0), touched(nf, 0);
    for (const SegmentPair& c : pairs) {
      const int a = s.fiber_of(c.i), b = s.fiber_of(c.j);
      if (a == b) continue;
      ++contacts[a];
      ++contacts[b];
    }
    for (const FiberPair& fp : touching) {
      ++touched[fp.a];
      ++touched[fp.b];
    }
    int largest = 0;  // floc 0 is the largest (ids by decreasing size)
    for (int f = 0; f < nf; ++f) largest += floc_of_fiber[f] == 0 ? 1 : 0;
    for (std::size_t k = 0; k < frames_.size(); ++k) {
      const FiberClass& c = P_.classes[k];
      PerClass& out = frames_[k];
      if (c.count == 0) continue;  // a share below one fiber of a small suspension
      std::vector<Vec3> own;
      double n_c = 0.0, n_fibers = 0.0, in_flocs = 0.0, in_largest = 0.0;
      for (int f = c.first_fiber; f < c.first_fiber + c.count; ++f) {
        own.push_back(centres[f]);
        n_c += contacts[f];
        n_fibers += touched[f];
        in_flocs += floc_of_fiber[f] >= 0 ? 1.0 : 0.0;
        in_largest += floc_of_fiber[f] == 0 ? 1.0 : 0.0;
      }
      const double count = c.count;
      out.n_c.push_back(n_c / count);
      out.n_c_fibers.push_back(n_fibers / count);
      out.in_flocs.push_back(in_flocs / count);
      out.in_largest.push_back(in_largest / count);
      if (largest > 0) out.share_of_largest.push_back(in_largest / largest);
      if (out.g) {
        out.g->add_frame(own, box);
        const BandPairs band =
            centre_pairs_in_band(own, box, kBandFromOverL * L_, kBandToOverL * L_);
        out.g_band.push_back(static_cast<double>(band.pairs) / band.ideal);
      }
    }
  }

  std::vector<ClassAnalysis> result() const {
    std::vector<ClassAnalysis> out;
    for (std::size_t k = 0; k < frames_.size(); ++k) {
      const FiberClass& c = P_.classes[k];
      const PerClass& f = frames_[k];
      ClassAnalysis a;
      a.segments = c.N_seg;
      a.fibers = c.count;
      a.stiffness = c.stiffness;
      if (f.g) {
        const PairDistribution g = f.g->result();
        a.g_001L = g_first_bin(g);
        a.g_001L_pairs = first_bin_pairs(g);
        a.g_001L_ideal_pairs = first_bin_ideal_pairs(g);
        a.g_band = batch_mean(f.g_band);
      }
      a.n_c = batch_mean(f.n_c);
      a.n_c_fibers = batch_mean(f.n_c_fibers);
      a.in_flocs = batch_mean(f.in_flocs);
      a.in_largest = batch_mean(f.in_largest);
      a.share_of_largest = batch_mean(f.share_of_largest);
      out.push_back(a);
    }
    return out;
  }

 private:
  struct PerClass {
    std::optional<PairDistributionAccumulator> g;  // none for a class of one fiber
    std::vector<double> g_band, n_c, n_c_fibers, in_flocs, in_largest, share_of_largest;
  };
  const Params& P_;
  double L_;
  std::vector<PerClass> frames_;
};

// (2)-(4): over the window frames g(r) of the centres, <pp>, percolation of the largest floc,
// the close pairs of the window's first frame kept in its last, and the measures beside the
// criterion; over every frame the flocs against strain.
void analyse_structure(const TrajectoryReader& reader, const WindowFrames& w,
                       const AnalysisOptions& options, TrajectoryAnalysis& a) {
  const Params P = make_params(parse_scene(reader.scene_text(), "/parameters/scene").model);
  const double L = attribute_double(reader.parameters(), "fiber_length");
  // g(r) counts pairs of fiber centres: a single fiber has none, and g, its verdict and the
  // close pairs are then undefined rather than zero.
  const bool pairs_defined = reader.fibers() >= 2;
  if (!pairs_defined)
    a.undefined.push_back(fmt::format(
        "g(r), g(0.01L), the verdict and the close pairs: they count pairs of fiber centres, "
        "and the run has {} fiber", reader.fibers()));

  std::optional<PairDistributionAccumulator> g;
  if (pairs_defined) g.emplace(reader.box_side(), L, options.bin_width);
  State s;
  s.set_fiber_lengths(reader.fiber_lengths());
  const int fibers = static_cast<int>(reader.fibers());
  Mat3 pp_sum = Mat3::Zero();
  NeighborSearch search(P, 1);  // one cell list for every frame
  std::vector<Contact> contacts;
  std::vector<SegmentPair> pairs;
  int spanning_frames = 0;
  std::vector<Vec3> first_centres, last_centres;  // of the window's first and last frames
  std::vector<double> g_band, n_c_segments, n_c_fibers, elastic;
  std::array<std::vector<double>, 3> S_lowest;
  std::map<int, std::int64_t> flocs_of_size;  // summed over the window frames
  ClassFrames by_class(P, reader.box_side(), L, options.bin_width);
  const FrameWindow& window = w.window;
  for (std::size_t k = 0; k < w.frames.size(); ++k) {
    const Frame& frame = w.frames[k];
    s.r = frame.r;
    s.q = frame.q;
    search.find(s, frame.box, contacts);
    const FlocPercolation spans = floc_percolation(s, frame.box, contacts);
    pairs.clear();
    for (const Contact& c : contacts) pairs.push_back({c.seg_a, c.seg_b});
    const std::vector<FiberPair> touching = fibers_in_contact(pairs, SegmentFibers(s));
    const double fiber_contacts =
        2.0 * static_cast<double>(touching.size()) / static_cast<double>(fibers);
    const double segment_contacts = contacts_per_fiber(pairs, SegmentFibers(s), fibers);
    const auto large = std::count_if(spans.sizes.begin(), spans.sizes.end(), [&](int size) {
      return size >= kLargeFlocShare * fibers;
    });
    const double energy = bending_energy(P, s) / static_cast<double>(fibers);
    a.floc_series.push_back({frame.strain, static_cast<int>(spans.sizes.size()),
                             static_cast<int>(large), spans.sizes.empty() ? 0 : spans.sizes.front(),
                             spans.largest_spans(), fiber_contacts, segment_contacts, energy});
    if (k < window.begin || k >= window.end) continue;

    const std::vector<Vec3> centres = fiber_centers(s);
    if (k == window.begin) first_centres = centres;
    if (k + 1 == window.end) last_centres = centres;
    if (g) {
      g->add_frame(centres, frame.box);
      const BandPairs band =
          centre_pairs_in_band(centres, frame.box, kBandFromOverL * L, kBandToOverL * L);
      g_band.push_back(static_cast<double>(band.pairs) / band.ideal);
      const LowestModes modes = lowest_modes(centres, frame.box);
      for (int m = 0; m < 3; ++m) S_lowest[m].push_back(modes.S[m]);
      a.S_k_side = modes.k_side;
    }
    pp_sum += orientation_tensor(std::span<const Quat>(frame.q));
    spanning_frames += spans.largest_spans() ? 1 : 0;
    if (k + 1 == window.end && !spans.spans.empty()) a.largest_floc_spans = spans.spans[0];
    n_c_segments.push_back(segment_contacts);
    elastic.push_back(energy);
    n_c_fibers.push_back(fiber_contacts);
    for (const int size : spans.sizes) ++flocs_of_size[size];
    if (by_class.active())
      by_class.add_frame(s, frame.box, centres, pairs, touching, spans.floc_of_fiber);
  }
  a.classes = by_class.result();
  const auto window_frames = static_cast<double>(window.size());
  a.largest_floc_spans_share = static_cast<double>(spanning_frames) / window_frames;
  a.pp = pp_sum / window_frames;
  a.n_c_segment_pairs = batch_mean(n_c_segments);
  a.n_c_fibers = batch_mean(n_c_fibers);
  a.elastic_energy = batch_mean(elastic);
  for (const auto& [size, count] : flocs_of_size)
    a.floc_size_distribution.push_back(
        {size, static_cast<double>(count) / window_frames,
         static_cast<double>(size) * static_cast<double>(count) / (window_frames * fibers)});
  if (!g) {
    a.g_001L = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  a.g_band = batch_mean(g_band);
  for (int m = 0; m < 3; ++m) a.S_lowest[m] = batch_mean(S_lowest[m]);
  const ClosePairsKept close =
      close_pairs_kept(first_centres, w.frames[window.begin].box, last_centres,
                       w.frames[window.end - 1].box, kClosePairRadiusOverL * L);
  a.close_pairs = close.pairs;
  a.close_pairs_kept = close.kept;
  a.g = g->result();
  a.g_001L = g_first_bin(a.g);
  a.flocculated = is_flocculated(a.g, options.g_threshold);
}

// (3) <n_c>(gamma) over the window and its plateau; (5) eta_sp = <sigma_p,xz> / (eta0 gammadot).
void analyse_observables(const TrajectoryReader& reader, TrajectoryAnalysis& a) {
  const auto names = reader.observable_names();
  auto has = [&](const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  if (has("contacts_per_fiber")) {
    const Series nc = reader.read_observable("contacts_per_fiber");
    const FrameWindow w = steady_state_window(nc.time, a.from_strain);
    a.n_c_plateau = test_plateau(nc.time, nc.values, w);
    a.n_c = a.n_c_plateau.mean;
  }
  if (has("stress")) {
    const Series st = reader.read_observable("stress");
    if (st.value_shape != std::vector<std::size_t>{3, 3})
      throw TrajectoryError("/observables/stress/value: entries are not 3x3");
    const FrameWindow w = steady_state_window(st.time, a.from_strain);
    if (!w.empty()) {
      double sum = 0.0;
      for (std::size_t k = w.begin; k < w.end; ++k) sum += st.values[9 * k + 2];  // xz
      a.eta_sp = sum / static_cast<double>(w.size());
    }
  }
}

// (4) The flocs of the last frame: connected components of its contact graph, by size.
void analyse_flocs(const Frame& last, TrajectoryAnalysis& a) {
  const std::vector<std::int32_t>& floc = last.floc_id;
  if (floc.empty()) return;
  std::map<int, int> sizes;
  for (int id : floc)
    if (id >= 0) ++sizes[id];
  for (const auto& [id, size] : sizes) a.floc_sizes.push_back(size);
  std::sort(a.floc_sizes.rbegin(), a.floc_sizes.rend());
  if (!a.floc_sizes.empty())
    a.largest_floc_share =
        static_cast<double>(a.floc_sizes.front()) / static_cast<double>(floc.size());
  a.single_floc = !a.floc_sizes.empty() && static_cast<std::size_t>(a.floc_sizes.front()) == floc.size();
}

}  // namespace

std::optional<double> largest_floc_halved_at(const std::vector<FlocFrame>& series) {
  if (series.empty() || series.front().largest < 2) return std::nullopt;
  for (const FlocFrame& f : series)
    if (2 * f.largest <= series.front().largest) return f.strain;
  return std::nullopt;
}

WindowMean batch_mean(std::span<const double> per_frame) {
  WindowMean m;
  const std::size_t n = per_frame.size();
  if (n == 0) return m;
  double sum = 0.0;
  for (const double v : per_frame) sum += v;
  m.mean = sum / static_cast<double>(n);
  const std::size_t blocks = std::min<std::size_t>(10, n);
  if (blocks < 2) return m;
  // Block b holds frames [b n / blocks, (b + 1) n / blocks).
  double s2 = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t begin = b * n / blocks, end = (b + 1) * n / blocks;
    double block = 0.0;
    for (std::size_t k = begin; k < end; ++k) block += per_frame[k];
    block /= static_cast<double>(end - begin);
    s2 += (block - m.mean) * (block - m.mean);
  }
  const auto B = static_cast<double>(blocks);
  m.error = std::sqrt(s2 / (B - 1.0) / B);
  return m;
}

TrajectoryAnalysis analyze_trajectory(const TrajectoryReader& reader,
                                      const AnalysisOptions& options) {
  const WindowFrames w = read_window(reader, options);
  TrajectoryAnalysis a;
  a.fibers = static_cast<int>(reader.fibers());
  a.g_threshold = options.g_threshold;
  a.strain_reached = w.strain.back();
  a.from_strain = w.window.strain_begin;
  a.to_strain = w.window.strain_end;
  a.frames = static_cast<int>(w.window.size());
  analyse_structure(reader, w, options, a);
  analyse_observables(reader, a);
  analyse_flocs(w.frames.back(), a);
  const double L = attribute_double(reader.parameters(), "fiber_length");
  a.box = reader.box_side() / L;
  const auto spread = [&](const Frame& f) {
    State s;
    s.set_fiber_lengths(reader.fiber_lengths());
    s.r = f.r;
    return largest_center_distance(s, f.box) / L;
  };
  a.largest_center_distance_first = spread(reader.read_frame(0));
  a.largest_center_distance_last = spread(w.frames.back());
  a.largest_floc_halved_at = largest_floc_halved_at(a.floc_series);
  return a;
}

AnalysisRecord to_record(const TrajectoryAnalysis& a) {
  AnalysisRecord r;
  r.attributes["g_001L"] = a.g_001L;
  r.attributes["flocculated"] = static_cast<std::int64_t>(a.flocculated);
  r.attributes["g_threshold"] = a.g_threshold;
  r.attributes["g_001L_pairs"] = first_bin_pairs(a.g);
  r.attributes["g_001L_ideal_pairs"] = first_bin_ideal_pairs(a.g);
  if (!a.undefined.empty()) r.attributes["undefined"] = joined(a.undefined, "; ");
  r.attributes["n_c"] = a.n_c;
  r.attributes["steady"] = static_cast<std::int64_t>(a.n_c_plateau.steady);
  r.attributes["n_c_relative_change"] = a.n_c_plateau.relative_change;
  r.attributes["from_strain"] = a.from_strain;
  r.attributes["to_strain"] = a.to_strain;
  r.attributes["frames"] = static_cast<std::int64_t>(a.frames);
  r.attributes["largest_floc_share"] = a.largest_floc_share;
  r.attributes["single_floc"] = static_cast<std::int64_t>(a.single_floc);
  r.attributes["largest_floc_spans_share"] = a.largest_floc_spans_share;
  r.attributes["largest_floc_spans"] = axes_text(a.largest_floc_spans);
  r.attributes["close_pairs"] = a.close_pairs;
  r.attributes["close_pairs_kept"] = a.close_pairs_kept;
  r.attributes["largest_center_distance_first"] = a.largest_center_distance_first;
  r.attributes["largest_center_distance_last"] = a.largest_center_distance_last;
  if (a.eta_sp) r.attributes["eta_sp"] = *a.eta_sp;
  const std::size_t bins = a.g.g.size();
  Array table{{bins, 3}, {}};
  for (std::size_t k = 0; k < bins; ++k)
    table.values.insert(table.values.end(), {a.g.r_over_L[k], a.g.g[k], a.g.g_error[k]});
  if (bins > 0) r.datasets["g_r"] = table;  // columns r/L, g, standard error
  Array pp{{3, 3}, {}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pp.values.push_back(a.pp(i, j));
  r.datasets["pp"] = pp;
  r.attributes["g_band"] = a.g_band.mean;
  r.attributes["g_band_error"] = a.g_band.error;
  r.attributes["n_c_segment_pairs"] = a.n_c_segment_pairs.mean;
  r.attributes["n_c_segment_pairs_error"] = a.n_c_segment_pairs.error;
  r.attributes["n_c_fibers"] = a.n_c_fibers.mean;
  r.attributes["n_c_fibers_error"] = a.n_c_fibers.error;
  r.attributes["elastic_energy"] = a.elastic_energy.mean;
  r.attributes["elastic_energy_error"] = a.elastic_energy.error;
  for (int m = 0; m < 3; ++m) {
    r.attributes[fmt::format("S_{}", kModeNames[m])] = a.S_lowest[m].mean;
    r.attributes[fmt::format("S_{}_error", kModeNames[m])] = a.S_lowest[m].error;
  }
  if (!a.floc_size_distribution.empty()) {
    // columns: fibers per floc, flocs per window frame, share of the fibers held
    Array sizes{{a.floc_size_distribution.size(), 3}, {}};
    for (const FlocSizeCount& c : a.floc_size_distribution)
      sizes.values.insert(sizes.values.end(),
                          {static_cast<double>(c.size), c.flocs_per_frame, c.fiber_share});
    r.datasets["floc_size_distribution"] = sizes;
  }
  if (!a.floc_series.empty()) {
    // columns: strain, flocs, flocs of >= 10 % of the fibers, fibers in the largest, largest
    // joined to its image (0/1), other fibers touched per fiber, segment pairs per fiber,
    // elastic energy per fiber
    Array series{{a.floc_series.size(), 8}, {}};
    for (const FlocFrame& f : a.floc_series)
      series.values.insert(series.values.end(),
                           {f.strain, static_cast<double>(f.flocs),
                            static_cast<double>(f.large_flocs), static_cast<double>(f.largest),
                            f.largest_spans ? 1.0 : 0.0, f.n_c_fibers, f.n_c_segment_pairs,
                            f.elastic_energy});
    r.datasets["floc_series"] = series;
  }
  if (!a.classes.empty()) {
    // One row per class, columns: N_seg, fibers, S_eff, g(0.01L) and its first-bin pairs,
    // g over the band with its error, then mean and error of n_c (segment pairs), n_c (other
    // fibers), the share in flocs, the share in the largest floc, the share of the largest floc
    Array classes{{a.classes.size(), 17}, {}};
    for (const ClassAnalysis& c : a.classes)
      classes.values.insert(
          classes.values.end(),
          {static_cast<double>(c.segments), static_cast<double>(c.fibers), c.stiffness, c.g_001L,
           static_cast<double>(c.g_001L_pairs), c.g_band.mean, c.g_band.error, c.n_c.mean,
           c.n_c.error, c.n_c_fibers.mean, c.n_c_fibers.error, c.in_flocs.mean, c.in_flocs.error,
           c.in_largest.mean, c.in_largest.error, c.share_of_largest.mean,
           c.share_of_largest.error});
    r.datasets["classes"] = classes;
  }
  r.attributes["flocs"] = static_cast<std::int64_t>(a.floc_sizes.size());
  if (!a.floc_sizes.empty()) {
    Array flocs{{a.floc_sizes.size()}, {}};
    for (int size : a.floc_sizes) flocs.values.push_back(size);
    r.datasets["floc_sizes"] = flocs;
  }
  return r;
}

namespace {

std::string json_classes(const std::vector<ClassAnalysis>& classes) {
  std::string out = "[";
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const ClassAnalysis& c = classes[k];
    out += fmt::format(
        "{}{{\"segments\": {}, \"fibers\": {}, \"stiffness\": {}, \"g_001L\": {}, "
        "\"g_001L_pairs\": {}, \"g_001L_ideal_pairs\": {}, \"g_band\": {}, \"n_c\": {}, "
        "\"n_c_fibers\": {}, \"in_flocs\": {}, \"in_largest\": {}, \"share_of_largest\": {}}}",
        k ? ", " : "", c.segments, c.fibers, json_number(c.stiffness), json_number(c.g_001L),
        c.g_001L_pairs, json_number(c.g_001L_ideal_pairs), json_mean(c.g_band), json_mean(c.n_c),
        json_mean(c.n_c_fibers), json_mean(c.in_flocs), json_mean(c.in_largest),
        json_mean(c.share_of_largest));
  }
  return out + "]";
}

}  // namespace

std::string to_json(const TrajectoryAnalysis& a) {
  const auto num = json_number;
  std::string undefined;
  for (std::size_t k = 0; k < a.undefined.size(); ++k)
    undefined += fmt::format("{}{}", k ? ", " : "", json_string(a.undefined[k]));
  std::string pp = "[";
  for (int i = 0; i < 3; ++i) {
    pp += i ? ", [" : "[";
    for (int j = 0; j < 3; ++j) pp += fmt::format("{}{}", j ? ", " : "", num(a.pp(i, j)));
    pp += "]";
  }
  pp += "]";
  std::string flocs = "[";
  for (std::size_t k = 0; k < a.floc_sizes.size(); ++k)
    flocs += fmt::format("{}{}", k ? ", " : "", a.floc_sizes[k]);
  flocs += "]";
  std::string distribution = "[", series = "[";
  for (std::size_t k = 0; k < a.floc_size_distribution.size(); ++k) {
    const FlocSizeCount& c = a.floc_size_distribution[k];
    distribution += fmt::format("{}[{}, {}, {}]", k ? ", " : "", c.size, num(c.flocs_per_frame),
                                num(c.fiber_share));
  }
  for (std::size_t k = 0; k < a.floc_series.size(); ++k) {
    const FlocFrame& f = a.floc_series[k];
    series += fmt::format("{}[{}, {}, {}, {}, {}, {}, {}, {}]", k ? ", " : "", num(f.strain),
                          f.flocs, f.large_flocs, f.largest, f.largest_spans ? 1 : 0,
                          num(f.n_c_fibers), num(f.n_c_segment_pairs), num(f.elastic_energy));
  }
  const std::string beside = fmt::format(
      "\"g_band\": {{\"from_L\": {}, \"to_L\": {}, \"mean\": {}, \"error\": {}}}, "
      "\"structure_factor\": {}, \"n_c_segment_pairs\": {}, \"n_c_fibers\": {}, "
      "\"floc_size_distribution\": {}], \"floc_series_columns\": [\"strain\", \"flocs\", "
      "\"large_flocs\", \"largest\", \"largest_spans\", \"n_c_fibers\", \"n_c_segment_pairs\", "
      "\"elastic_energy\"], \"elastic_energy\": {}, "
      "\"floc_series\": {}], \"largest_floc_halved_at\": {}, \"fibers\": {}, \"box\": {}, "
      "\"classes\": {}, ",
      kBandFromOverL, kBandToOverL, num(a.g_band.mean), num(a.g_band.error),
      json_structure_factor(a.S_lowest, &a.S_k_side), json_mean(a.n_c_segment_pairs),
      json_mean(a.n_c_fibers), distribution, json_mean(a.elastic_energy), series,
      a.largest_floc_halved_at ? num(*a.largest_floc_halved_at) : std::string("null"), a.fibers,
      json_number(a.box), json_classes(a.classes));
  return fmt::format(
      "{{\"g_001L\": {}, \"flocculated\": {}, \"g_threshold\": {}, \"g_001L_pairs\": {}, "
      "\"g_001L_ideal_pairs\": {}, \"n_c\": {}, \"steady\": {}, "
      "\"n_c_relative_change\": {}, \"eta_sp\": {}, \"pp\": {}, \"from_strain\": {}, "
      "\"to_strain\": {}, \"strain_reached\": {}, \"frames\": {}, \"flocs\": {}, "
      "\"single_floc\": {}, \"largest_floc_share\": {}, \"largest_floc_spans_share\": {}, "
      "\"largest_floc_spans\": [{}, {}, {}], \"close_pairs\": {}, \"close_pairs_kept\": {}, "
      "\"largest_center_distance_first\": {}, \"largest_center_distance_last\": {}, {}"
      "\"g_r\": {}, \"undefined\": [{}]}}",
      num(a.g_001L), a.flocculated ? "true" : "false", num(a.g_threshold), first_bin_pairs(a.g),
      num(first_bin_ideal_pairs(a.g)), num(a.n_c),
      a.n_c_plateau.steady ? "true" : "false", num(a.n_c_plateau.relative_change),
      a.eta_sp ? num(*a.eta_sp) : "null", pp, num(a.from_strain), num(a.to_strain),
      num(a.strain_reached), a.frames, flocs, a.single_floc ? "true" : "false",
      num(a.largest_floc_share),
      num(a.largest_floc_spans_share), a.largest_floc_spans[0], a.largest_floc_spans[1],
      a.largest_floc_spans[2], a.close_pairs, num(a.close_pairs_kept),
      num(a.largest_center_distance_first), num(a.largest_center_distance_last), beside,
      json_g_r(a.g), undefined);
}

namespace {

// "mean +- error" (each with its fmt spec, e.g. ".3f"), or the mean alone where one frame leaves
// no error (batch_mean).
std::string mean_and_error(const WindowMean& m, std::string_view mean_spec,
                           std::string_view error_spec) {
  const std::string mean = fmt::format(fmt::runtime(fmt::format("{{:{}}}", mean_spec)), m.mean);
  if (!std::isfinite(m.error)) return mean + " (one frame: no error)";
  return mean + " +- " + fmt::format(fmt::runtime(fmt::format("{{:{}}}", error_spec)), m.error);
}

std::string mean_and_error(const WindowMean& m, std::string_view spec) {
  return mean_and_error(m, spec, spec);
}

WindowMean percent(const WindowMean& m) { return {100.0 * m.mean, 100.0 * m.error}; }

}  // namespace

std::string summary_text(const TrajectoryAnalysis& a) {
  std::string s;
  s += fmt::format("  window        strain {:.4g} .. {:.4g} ({} frames; run reached {:.4g})\n",
                   a.from_strain, a.to_strain, a.frames, a.strain_reached);
  if (a.g.g.empty())
    s += "  g(0.01L)      undefined\n";
  else
    s += fmt::format("  g(0.01L)      {:.3f}  ->  {} (threshold {}; from {} centre pairs in the "
                     "first bin, an ideal gas gives {:.1f})\n",
                     a.g_001L, a.flocculated ? "FLOCCULATED" : "homogeneous", a.g_threshold,
                     a.g.pairs.front(), a.g.ideal_pairs.front());
  for (const std::string& line : a.undefined) s += "  undefined     " + line + "\n";
  if (std::isfinite(a.g_band.mean))
    s += fmt::format("  g over band   {}  (g(r) over {}-{} L; ideal gas 1)\n",
                     mean_and_error(a.g_band, ".3f"), kBandFromOverL, kBandToOverL);
  if (std::isfinite(a.S_lowest[0].mean))
    s += fmt::format("  S(k) lowest   flow {}, vorticity {}, gradient {}  (fiber centres; ideal "
                     "gas 1)\n",
                     mean_and_error(a.S_lowest[0], ".2f"), mean_and_error(a.S_lowest[1], ".2f"),
                     mean_and_error(a.S_lowest[2], ".2f"));
  const PlateauTest& pt = a.n_c_plateau;
  s += pt.samples < PlateauCriterion{}.min_samples
           ? fmt::format("  <n_c>         {:.3f}  (steady state not judged: {} frames in the window, "
                         "{} needed)\n", a.n_c, pt.samples, PlateauCriterion{}.min_samples)
           : fmt::format("  <n_c>         {:.3f}  ({}: change {:+.1f}% over the window)\n", a.n_c,
                         pt.steady ? "steady" : "NOT steady yet", 100.0 * pt.relative_change);
  if (std::isfinite(a.n_c_fibers.mean))
    s += fmt::format("  <n_c> 2 ways  {} other fibers touched per fiber; {} segment pairs (from "
                     "the window frames)\n",
                     mean_and_error(a.n_c_fibers, ".3f"), mean_and_error(a.n_c_segment_pairs, ".3f"));
  if (std::isfinite(a.elastic_energy.mean))
    s += fmt::format("  elastic       {} eta0 gammadot b^3 per fiber stored in the joints\n",
                     mean_and_error(a.elastic_energy, ".4g", ".2g"));
  if (a.eta_sp) s += fmt::format("  eta_sp        {:.4g}\n", *a.eta_sp);
  s += fmt::format("  <pp>_xz       {:+.4f}   diag ({:.3f}, {:.3f}, {:.3f})\n", a.pp(0, 2), a.pp(0, 0),
                   a.pp(1, 1), a.pp(2, 2));
  std::string sizes;
  for (std::size_t k = 0; k < std::min<std::size_t>(a.floc_sizes.size(), 8); ++k)
    sizes += fmt::format("{}{}", k ? " " : "", a.floc_sizes[k]);
  if (a.floc_sizes.size() > 8) sizes += " ...";
  s += fmt::format("  flocs         {} (sizes {}; largest holds {:.0f}% of fibers)\n",
                   a.floc_sizes.size(), sizes.empty() ? "-" : sizes, 100.0 * a.largest_floc_share);
  if (!a.floc_size_distribution.empty()) {
    // The fiber-weighted mean floc size: the size of the floc an average fiber in a floc is in.
    double share = 0.0, weighted = 0.0, per_frame = 0.0;
    for (const FlocSizeCount& c : a.floc_size_distribution) {
      share += c.fiber_share;
      weighted += c.size * c.fiber_share;
      per_frame += c.flocs_per_frame;
    }
    s += fmt::format("  floc sizes    over the window: {:.1f} flocs per frame holding {:.0f}% of the "
                     "fibers; a fiber in a floc is in one of {:.1f} fibers on average\n",
                     per_frame, 100.0 * share, weighted / share);
  }
  if (!a.floc_sizes.empty())
    s += fmt::format("  box spanning  largest floc joined to its own image in {:.0f}% of window "
                     "frames (last frame: {})\n",
                     100.0 * a.largest_floc_spans_share, axes_text(a.largest_floc_spans));
  for (std::size_t k = 0; k < a.classes.size(); ++k) {
    const ClassAnalysis& c = a.classes[k];
    if (c.fibers == 0) {
      s += fmt::format("  class {}       N_seg {}, no fibers (its share is below one)\n", k,
                       c.segments);
      continue;
    }
    s += fmt::format("  class {}       N_seg {}, {} fibers, S_eff {:.3g}: <n_c> {}, other fibers "
                     "{}; in flocs {}%, in the largest {}%, {}% of the largest; g(0.01L) within "
                     "the class {}\n",
                     k, c.segments, c.fibers, c.stiffness, mean_and_error(c.n_c, ".3f", ".2f"),
                     mean_and_error(c.n_c_fibers, ".3f", ".2f"),
                     mean_and_error(percent(c.in_flocs), ".0f"),
                     mean_and_error(percent(c.in_largest), ".0f"),
                     mean_and_error(percent(c.share_of_largest), ".0f"),
                     std::isfinite(c.g_001L)
                         ? fmt::format("{:.2f} ({} pairs, ideal {:.1f})", c.g_001L,
                                       c.g_001L_pairs, c.g_001L_ideal_pairs)
                         : std::string("undefined (one fiber)"));
  }
  if (!a.floc_series.empty() && a.floc_series.front().largest >= 2) {
    const FlocFrame &first = a.floc_series.front(), &last = a.floc_series.back();
    s += fmt::format("  floc kept     the first frame's largest floc holds {} fibers, the "
                     "last frame's {}; {}\n",
                     first.largest, last.largest,
                     a.largest_floc_halved_at
                         ? fmt::format("half or fewer from strain {:.4g}",
                                       *a.largest_floc_halved_at)
                         : fmt::format("never half or fewer up to strain {:.4g}", last.strain));
  }
  if (a.frames >= 2 && a.close_pairs > 0)
    s += fmt::format("  close pairs   {:.0f}% of the {} centre pairs within 0.1 L at strain {:.4g} are "
                     "within it at {:.4g}\n",
                     100.0 * a.close_pairs_kept, a.close_pairs, a.from_strain, a.to_strain);
  // A structure that keeps its close pairs through the window is one arrangement: the first
  // bins of g(r) count the same few pairs in every frame, and g(0.01L) is then one sample. A
  // floc joined to its own image cannot turn in the shear, which is how a floc freezes.
  const bool spans = a.largest_floc_spans_share >= 0.5 && a.largest_floc_share >= 0.5;
  if (a.frames >= 2 && a.close_pairs >= kFewestClosePairs && a.close_pairs_kept >= kFrozenShare) {
    s += "  note          most close pairs last the window: g(r) at small r samples few arrangements,\n"
         "                not an average over many (compare windows with --from";
    s += spans ? "; the largest floc\n                spans the box and is held by its images: "
                 "try a larger box, suspension.box)\n"
               : ")\n";
  }
  return s;
}

PooledAnalysis pool_analyses(std::vector<std::string> files,
                             const std::vector<std::map<std::string, AttributeValue>>& parameters,
                             std::vector<TrajectoryAnalysis> runs) {
  if (runs.empty() || files.size() != runs.size() || parameters.size() != runs.size())
    throw std::invalid_argument("pool_analyses: one file, parameter set and analysis per run");
  PooledAnalysis p;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto seed = parameters[i].find("seed");
    if (seed == parameters[i].end() || !std::holds_alternative<std::int64_t>(seed->second))
      throw TrajectoryError(files[i] + ": /parameters has no integer seed");
    p.seeds.push_back(std::get<std::int64_t>(seed->second));
  }
  for (std::size_t i = 1; i < runs.size(); ++i) {
    // Every key of either run, except the seed, must agree.
    std::map<std::string, AttributeValue> keys = parameters[0];
    keys.insert(parameters[i].begin(), parameters[i].end());
    for (const auto& [key, unused] : keys) {
      if (key == "seed") continue;
      const auto a = parameters[0].find(key), b = parameters[i].find(key);
      const std::string va = a == parameters[0].end() ? "absent" : value_text(a->second);
      const std::string vb = b == parameters[i].end() ? "absent" : value_text(b->second);
      if (va != vb)
        throw TrajectoryError(fmt::format(
            "{} is not a realisation of the suspension of {}: {} is {} there and {} here "
            "(realisations differ only in run.seed)", files[i], files[0], key, va, vb));
    }
    for (std::size_t j = 0; j < i; ++j)
      if (p.seeds[i] == p.seeds[j])
        throw TrajectoryError(fmt::format(
            "{} and {} both have seed {}: the same realisation counted twice (pool runs of "
            "different run.seed)", files[j], files[i], p.seeds[i]));
    if (runs[i].g_threshold != runs[0].g_threshold)
      throw TrajectoryError(fmt::format("{} and {} judge g(0.01L) against {} and {}", files[0],
                                        files[i], runs[0].g_threshold, runs[i].g_threshold));
  }

  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].g.g.empty())
      throw TrajectoryError(fmt::format("{}: g(r) is undefined for this run ({}), so it cannot be "
                                        "pooled", files[i], joined(runs[i].undefined, "; ")));
  std::vector<PairDistribution> parts;
  double n_c_sum = 0.0, eta_sum = 0.0, kept_pairs = 0.0;
  bool every_eta = true;
  p.steady = true;
  for (const TrajectoryAnalysis& r : runs) {
    parts.push_back(r.g);
    n_c_sum += r.n_c;
    p.steady = p.steady && r.n_c_plateau.steady;
    every_eta = every_eta && r.eta_sp.has_value();
    if (r.eta_sp) eta_sum += *r.eta_sp;
    p.close_pairs += r.close_pairs;
    kept_pairs += r.close_pairs_kept * static_cast<double>(r.close_pairs);
  }
  try {
    p.g = pool_realisations(parts);
  } catch (const std::invalid_argument& e) {
    throw TrajectoryError(fmt::format("{} ... {}: {}", files.front(), files.back(), e.what()));
  }
  const auto R = static_cast<double>(runs.size());
  // Mean of the runs' window means; the error from their spread, s / sqrt(R).
  const auto over_runs = [&](auto value_of) {
    WindowMean m;
    double sum = 0.0, s2 = 0.0;
    for (const TrajectoryAnalysis& r : runs) sum += value_of(r);
    m.mean = sum / R;
    if (runs.size() < 2) return m;
    for (const TrajectoryAnalysis& r : runs) s2 += (value_of(r) - m.mean) * (value_of(r) - m.mean);
    m.error = std::sqrt(s2 / (R - 1.0) / R);
    return m;
  };
  p.g_band = over_runs([](const TrajectoryAnalysis& r) { return r.g_band.mean; });
  p.n_c_fibers = over_runs([](const TrajectoryAnalysis& r) { return r.n_c_fibers.mean; });
  for (int m = 0; m < 3; ++m)
    p.S_lowest[m] = over_runs([m](const TrajectoryAnalysis& r) { return r.S_lowest[m].mean; });
  p.g_001L = g_first_bin(p.g);
  p.g_001L_error = p.g.g_error.front();
  p.g_threshold = runs[0].g_threshold;
  p.flocculated = is_flocculated(p.g, p.g_threshold);
  p.n_c = n_c_sum / R;
  if (every_eta) p.eta_sp = eta_sum / R;
  if (p.close_pairs > 0) p.close_pairs_kept = kept_pairs / static_cast<double>(p.close_pairs);
  p.files = std::move(files);
  p.runs = std::move(runs);
  return p;
}

std::string to_json(const PooledAnalysis& a) {
  const auto num = json_number;
  std::string files, seeds, runs;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    files += fmt::format("{}{}", i ? ", " : "", json_string(a.files[i]));
    seeds += fmt::format("{}{}", i ? ", " : "", a.seeds[i]);
    runs += fmt::format("{}{}", i ? ", " : "", to_json(a.runs[i]));
  }
  return fmt::format(
      "{{\"realisations\": {}, \"files\": [{}], \"seeds\": [{}], \"g_001L\": {}, "
      "\"g_001L_error\": {}, \"flocculated\": {}, \"g_threshold\": {}, \"g_001L_pairs\": {}, "
      "\"g_001L_ideal_pairs\": {}, \"n_c\": {}, \"steady\": {}, \"eta_sp\": {}, "
      "\"close_pairs\": {}, \"close_pairs_kept\": {}, \"single_floc\": {}, "
      "\"g_band\": {}, \"structure_factor\": {}, \"n_c_fibers\": {}, \"g_r\": {}, "
      "\"runs\": [{}]}}",
      a.runs.size(), files, seeds, num(a.g_001L), num(a.g_001L_error),
      a.flocculated ? "true" : "false", num(a.g_threshold), a.g.pairs.front(),
      num(a.g.ideal_pairs.front()), num(a.n_c), a.steady ? "true" : "false",
      a.eta_sp ? num(*a.eta_sp) : "null", a.close_pairs, num(a.close_pairs_kept),
      std::all_of(a.runs.begin(), a.runs.end(),
                  [](const TrajectoryAnalysis& r) { return r.single_floc; })
          ? "true"
          : "false",
      json_mean(a.g_band), json_structure_factor(a.S_lowest, nullptr), json_mean(a.n_c_fibers),
      json_g_r(a.g), runs);
}

std::string summary_text(const PooledAnalysis& a) {
  std::string seeds, per_run;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    seeds += fmt::format("{}{}", i ? ", " : "", a.seeds[i]);
    per_run += fmt::format("{}{:.2f}", i ? ", " : "", a.runs[i].g_001L);
  }
  std::string s;
  s += fmt::format("  realisations  {} (seeds {}), g(r) pooled over their {} window frames\n",
                   a.runs.size(), seeds, a.g.frames);
  s += fmt::format("  g(0.01L)      {:.3f} +- {:.3f}  ->  {} (threshold {}; {} centre pairs in the "
                   "first bin, an ideal gas gives {:.1f}; per run {})\n",
                   a.g_001L, a.g_001L_error, a.flocculated ? "FLOCCULATED" : "homogeneous",
                   a.g_threshold, a.g.pairs.front(), a.g.ideal_pairs.front(), per_run);
  s += fmt::format("  <n_c>         {:.3f}  (mean of the runs; {})\n", a.n_c,
                   a.steady ? "steady in every run" : "NOT steady in every run");
  s += fmt::format("  g over band   {:.3f} +- {:.3f}  (g(r) over {}-{} L, mean of the runs)\n",
                   a.g_band.mean, a.g_band.error, kBandFromOverL, kBandToOverL);
  s += fmt::format("  S(k) lowest   flow {:.2f} +- {:.2f}, vorticity {:.2f} +- {:.2f}, gradient "
                   "{:.2f} +- {:.2f}  (mean of the runs)\n",
                   a.S_lowest[0].mean, a.S_lowest[0].error, a.S_lowest[1].mean,
                   a.S_lowest[1].error, a.S_lowest[2].mean, a.S_lowest[2].error);
  s += fmt::format("  <n_c> fibers  {:.3f} +- {:.3f}  (other fibers touched per fiber, mean of the "
                   "runs)\n", a.n_c_fibers.mean, a.n_c_fibers.error);
  if (a.eta_sp) s += fmt::format("  eta_sp        {:.4g}  (mean of the runs)\n", *a.eta_sp);
  if (a.close_pairs > 0)
    s += fmt::format("  close pairs   {:.0f}% of the {} centre pairs within 0.1 L at the windows' "
                     "starts are within it at their ends\n",
                     100.0 * a.close_pairs_kept, a.close_pairs);
  // +- is the spread between the runs: with few realisations of a frozen floc it is as large as
  // the value, and only more realisations (or a larger box) narrow it.
  if (a.runs.size() >= 2 && a.g_001L_error > 0.0 &&
      (a.g_001L - a.g_001L_error < a.g_threshold) != (a.g_001L + a.g_001L_error < a.g_threshold))
    s += "  note          the threshold lies within one standard error of the pooled g(0.01L):\n"
         "                the verdict needs more realisations (run.seed) or a larger box\n";
  return s;
}

}  // namespace flocsim
