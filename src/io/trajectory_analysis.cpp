#include "io/trajectory_analysis.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "dynamics/neighbor_search.h"
#include "io/scene.h"
#include "metrics/orientation.h"
#include "metrics/percolation.h"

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

}  // namespace

TrajectoryAnalysis analyze_trajectory(const TrajectoryReader& reader,
                                      const AnalysisOptions& options) {
  const std::int64_t n = reader.frames();
  if (n < 1) throw TrajectoryError("the trajectory has no frames");
  const auto params = reader.parameters();
  const double L = attribute_double(params, "fiber_length");

  std::vector<double> strain(n);
  std::vector<Frame> frames;
  frames.reserve(n);
  for (std::int64_t k = 0; k < n; ++k) {
    frames.push_back(reader.read_frame(k));
    strain[k] = frames.back().strain;
  }
  const FrameWindow window = options.from_strain ? steady_state_window(strain, *options.from_strain)
                                                 : steady_state_window(strain);

  TrajectoryAnalysis a;
  a.g_threshold = options.g_threshold;
  a.strain_reached = strain.back();
  a.from_strain = window.strain_begin;
  a.to_strain = window.strain_end;
  a.frames = static_cast<int>(window.size());
  if (window.empty()) throw TrajectoryError(fmt::format(
      "no frames in the analysis window from strain {} (the run reached {})",
      options.from_strain.value_or(0.0), strain.back()));

  PairDistributionAccumulator acc(reader.box_side(), L, options.bin_width);
  State s;
  s.segments_per_fiber = reader.segments_per_fiber();
  Mat3 pp_sum = Mat3::Zero();
  const Params P = make_params(parse_scene(reader.scene_text(), "/parameters/scene").model);
  NeighborSearch search(P, 1);  // one cell list for every window frame
  std::vector<Contact> contacts;
  int spanning_frames = 0;
  std::vector<Vec3> first_centres, last_centres;  // of the window's first and last frames
  for (std::size_t k = window.begin; k < window.end; ++k) {
    s.r = frames[k].r;
    s.q = frames[k].q;
    const std::vector<Vec3> centres = fiber_centers(s);
    if (k == window.begin) first_centres = centres;
    if (k + 1 == window.end) last_centres = centres;
    acc.add_frame(centres, frames[k].box);
    pp_sum += orientation_tensor(std::span<const Quat>(frames[k].q));
    search.find(s, frames[k].box, contacts);
    const FlocPercolation spans = floc_percolation(s, frames[k].box, contacts);
    spanning_frames += spans.largest_spans() ? 1 : 0;
    if (k + 1 == window.end && !spans.spans.empty()) a.largest_floc_spans = spans.spans[0];
  }
  a.largest_floc_spans_share = static_cast<double>(spanning_frames) / static_cast<double>(window.size());
  const ClosePairsKept close =
      close_pairs_kept(first_centres, frames[window.begin].box, last_centres,
                       frames[window.end - 1].box, kClosePairRadiusOverL * L);
  a.close_pairs = close.pairs;
  a.close_pairs_kept = close.kept;
  a.g = acc.result();
  a.g_001L = g_first_bin(a.g);
  a.flocculated = is_flocculated(a.g, options.g_threshold);
  a.pp = pp_sum / static_cast<double>(window.size());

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
    const FrameWindow w = steady_state_window(st.time, a.from_strain);
    if (!w.empty()) {
      double sum = 0.0;
      for (std::size_t k = w.begin; k < w.end; ++k) sum += st.values[9 * k + 2];  // xz
      a.eta_sp = sum / static_cast<double>(w.size());
    }
  }
  const std::vector<std::int32_t>& floc = frames.back().floc_id;
  if (!floc.empty()) {
    std::map<int, int> sizes;
    for (int id : floc)
      if (id >= 0) ++sizes[id];
    for (const auto& [id, size] : sizes) a.floc_sizes.push_back(size);
    std::sort(a.floc_sizes.rbegin(), a.floc_sizes.rend());
    if (!a.floc_sizes.empty())
      a.largest_floc_share = static_cast<double>(a.floc_sizes.front()) / static_cast<double>(floc.size());
  }
  return a;
}

AnalysisRecord to_record(const TrajectoryAnalysis& a) {
  AnalysisRecord r;
  r.attributes["g_001L"] = a.g_001L;
  r.attributes["flocculated"] = static_cast<std::int64_t>(a.flocculated);
  r.attributes["g_threshold"] = a.g_threshold;
  r.attributes["g_001L_pairs"] = a.g.pairs.front();
  r.attributes["g_001L_ideal_pairs"] = a.g.ideal_pairs.front();
  r.attributes["n_c"] = a.n_c;
  r.attributes["steady"] = static_cast<std::int64_t>(a.n_c_plateau.steady);
  r.attributes["n_c_relative_change"] = a.n_c_plateau.relative_change;
  r.attributes["from_strain"] = a.from_strain;
  r.attributes["to_strain"] = a.to_strain;
  r.attributes["frames"] = static_cast<std::int64_t>(a.frames);
  r.attributes["largest_floc_share"] = a.largest_floc_share;
  r.attributes["largest_floc_spans_share"] = a.largest_floc_spans_share;
  r.attributes["largest_floc_spans"] = axes_text(a.largest_floc_spans);
  r.attributes["close_pairs"] = a.close_pairs;
  r.attributes["close_pairs_kept"] = a.close_pairs_kept;
  if (a.eta_sp) r.attributes["eta_sp"] = *a.eta_sp;
  const std::size_t bins = a.g.g.size();
  Array table{{bins, 3}, {}};
  for (std::size_t k = 0; k < bins; ++k)
    table.values.insert(table.values.end(), {a.g.r_over_L[k], a.g.g[k], a.g.g_error[k]});
  r.datasets["g_r"] = table;  // columns r/L, g, standard error
  Array pp{{3, 3}, {}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pp.values.push_back(a.pp(i, j));
  r.datasets["pp"] = pp;
  r.attributes["flocs"] = static_cast<std::int64_t>(a.floc_sizes.size());
  if (!a.floc_sizes.empty()) {
    Array flocs{{a.floc_sizes.size()}, {}};
    for (int size : a.floc_sizes) flocs.values.push_back(size);
    r.datasets["floc_sizes"] = flocs;
  }
  return r;
}

std::string to_json(const TrajectoryAnalysis& a) {
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string("null"); };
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
  std::string g = "[";
  for (std::size_t k = 0; k < a.g.g.size(); ++k)
    g += fmt::format("{}[{}, {}]", k ? ", " : "", num(a.g.r_over_L[k]), num(a.g.g[k]));
  g += "]";
  return fmt::format(
      "{{\"g_001L\": {}, \"flocculated\": {}, \"g_threshold\": {}, \"g_001L_pairs\": {}, "
      "\"g_001L_ideal_pairs\": {}, \"n_c\": {}, \"steady\": {}, "
      "\"n_c_relative_change\": {}, \"eta_sp\": {}, \"pp\": {}, \"from_strain\": {}, "
      "\"to_strain\": {}, \"strain_reached\": {}, \"frames\": {}, \"flocs\": {}, "
      "\"largest_floc_share\": {}, \"largest_floc_spans_share\": {}, "
      "\"largest_floc_spans\": [{}, {}, {}], \"close_pairs\": {}, \"close_pairs_kept\": {}, "
      "\"g_r\": {}}}",
      num(a.g_001L), a.flocculated ? "true" : "false", num(a.g_threshold), a.g.pairs.front(),
      num(a.g.ideal_pairs.front()), num(a.n_c),
      a.n_c_plateau.steady ? "true" : "false", num(a.n_c_plateau.relative_change),
      a.eta_sp ? num(*a.eta_sp) : "null", pp, num(a.from_strain), num(a.to_strain),
      num(a.strain_reached), a.frames, flocs, num(a.largest_floc_share),
      num(a.largest_floc_spans_share), a.largest_floc_spans[0], a.largest_floc_spans[1],
      a.largest_floc_spans[2], a.close_pairs, num(a.close_pairs_kept), g);
}

std::string summary_text(const TrajectoryAnalysis& a) {
  std::string s;
  s += fmt::format("  window        strain {:.4g} .. {:.4g} ({} frames; run reached {:.4g})\n",
                   a.from_strain, a.to_strain, a.frames, a.strain_reached);
  s += fmt::format("  g(0.01L)      {:.3f}  ->  {} (threshold {}; from {} centre pairs in the first "
                   "bin, an ideal gas gives {:.1f})\n",
                   a.g_001L, a.flocculated ? "FLOCCULATED" : "homogeneous", a.g_threshold,
                   a.g.pairs.front(), a.g.ideal_pairs.front());
  const PlateauTest& pt = a.n_c_plateau;
  s += pt.samples < PlateauCriterion{}.min_samples
           ? fmt::format("  <n_c>         {:.3f}  (steady state not judged: {} frames in the window, "
                         "{} needed)\n", a.n_c, pt.samples, PlateauCriterion{}.min_samples)
           : fmt::format("  <n_c>         {:.3f}  ({}: change {:+.1f}% over the window)\n", a.n_c,
                         pt.steady ? "steady" : "NOT steady yet", 100.0 * pt.relative_change);
  if (a.eta_sp) s += fmt::format("  eta_sp        {:.4g}\n", *a.eta_sp);
  s += fmt::format("  <pp>_xz       {:+.4f}   diag ({:.3f}, {:.3f}, {:.3f})\n", a.pp(0, 2), a.pp(0, 0),
                   a.pp(1, 1), a.pp(2, 2));
  std::string sizes;
  for (std::size_t k = 0; k < std::min<std::size_t>(a.floc_sizes.size(), 8); ++k)
    sizes += fmt::format("{}{}", k ? " " : "", a.floc_sizes[k]);
  if (a.floc_sizes.size() > 8) sizes += " ...";
  s += fmt::format("  flocs         {} (sizes {}; largest holds {:.0f}% of fibers)\n",
                   a.floc_sizes.size(), sizes.empty() ? "-" : sizes, 100.0 * a.largest_floc_share);
  if (!a.floc_sizes.empty())
    s += fmt::format("  box spanning  largest floc joined to its own image in {:.0f}% of window "
                     "frames (last frame: {})\n",
                     100.0 * a.largest_floc_spans_share, axes_text(a.largest_floc_spans));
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

}  // namespace flocsim
