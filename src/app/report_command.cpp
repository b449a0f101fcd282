// `flocsim report`: one self-contained static HTML page per set of runs — the frame sequence as
// an animation coloured by tracked floc, g(r), <n_c>, floc count and size against strain as
// inline SVG plots, the verdict, parameters and wall time as tables. No network access: every
// script, style and plot is inline; the frames are PNG files beside the page, referenced by
// relative paths.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "app/commands.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "analysis/trajectory_analysis.h"
#include "analysis/trajectory_flocs.h"

#ifdef FLOCSIM_HAVE_RENDER
#include "render/scene.h"
#endif

namespace flocsim::app {

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

// ---- Plots as inline SVG -----------------------------------------------------------------

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> error;  // empty, or one standard error per point (drawn as bars)
  std::string color;
};

struct PlotLine {
  double y;
  std::string label;
};

// Tick positions covering [lo, hi] at a 1-2-5 step giving about five ticks.
std::vector<double> ticks(double lo, double hi) {
  const double range = hi - lo;
  const double raw = range / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  std::vector<double> out;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * range; t += step)
    out.push_back(std::abs(t) < 1e-12 * range ? 0.0 : t);
  return out;
}

std::string svg_plot(const std::string& title, const std::string& x_label, const std::string& y_label,
                     const std::vector<PlotSeries>& series, const std::vector<PlotLine>& lines = {}) {
  constexpr double W = 460, H = 300, left = 62, right = 14, top = 30, bottom = 46;
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0.0, y1 = -INFINITY;  // y from 0: counts, g, n_c
  for (const PlotSeries& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      const double e = s.error.empty() ? 0.0 : s.error[i];
      y0 = std::min(y0, s.y[i] - e);
      y1 = std::max(y1, s.y[i] + e);
    }
  for (const PlotLine& l : lines) y1 = std::max(y1, l.y);
  std::string svg = fmt::format(
      "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
      "viewBox=\"0 0 {} {}\" role=\"img\" aria-label=\"{}\">\n<text x=\"{}\" y=\"18\" "
      "text-anchor=\"middle\" class=\"title\">{}</text>\n",
      W, H, W, H, html_escape(title), W / 2, html_escape(title));
  if (!std::isfinite(x0)) return svg + fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">"
                                                   "not recorded</text></svg>\n", W / 2, H / 2);
  if (x1 <= x0) x1 = x0 + 1.0;
  if (y1 <= y0) y1 = y0 + 1.0;
  y1 += 0.05 * (y1 - y0);
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  auto py = [&](double y) { return H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom); };
  svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" class=\"frame\"/>\n", left,
                     top, W - left - right, H - top - bottom);
  for (const double t : ticks(x0, x1))
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" class=\"tick\"/>"
                       "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4:g}</text>\n",
                       px(t), H - bottom, H - bottom + 5, H - bottom + 18, t);
  for (const double t : ticks(y0, y1))
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" class=\"grid\"/>"
                       "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">{5:g}</text>\n",
                       left, py(t), W - right, left - 6, py(t) + 4, t);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     left + (W - left - right) / 2, H - 8, html_escape(x_label));
  svg += fmt::format("<text transform=\"translate(14 {}) rotate(-90)\" text-anchor=\"middle\">{}"
                     "</text>\n", top + (H - top - bottom) / 2, html_escape(y_label));
  for (const PlotLine& l : lines)
    svg += fmt::format("<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" class=\"threshold\"/>"
                       "<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\" class=\"note\">{}</text>\n",
                       left, py(l.y), W - right, py(l.y), W - right - 4, py(l.y) - 4,
                       html_escape(l.label));
  double legend_y = top + 14;
  for (const PlotSeries& s : series) {
    std::string points;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      points += fmt::format("{:.1f},{:.1f} ", px(s.x[i]), py(s.y[i]));
      if (!s.error.empty() && s.error[i] > 0)
        svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
                           "stroke=\"{3}\" class=\"errorbar\"/>\n",
                           px(s.x[i]), py(s.y[i] - s.error[i]), py(s.y[i] + s.error[i]), s.color);
    }
    svg += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" class=\"series\"/>\n",
                       points, s.color);
    if (!s.name.empty()) {
      svg += fmt::format("<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" stroke=\"{}\" "
                         "class=\"series\"/><text x=\"{}\" y=\"{:.1f}\">{}</text>\n",
                         W - right - 150, legend_y - 4, W - right - 130, legend_y - 4, s.color,
                         W - right - 124, legend_y, html_escape(s.name));
      legend_y += 15;
    }
  }
  return svg + "</svg>\n";
}

const char* series_colors[] = {"#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad", "#d35400", "#555555"};

// ---- One run ----------------------------------------------------------------------------

struct RunReport {
  std::string file, scene_name, description, scene_text;
  std::map<std::string, AttributeValue> parameters;
  TrajectoryAnalysis analysis;
  std::optional<double> wall_seconds;       // every attempt of the run [s]
  std::optional<double> last_wall_seconds;  // its last process alone, where it was resumed [s]
  Series n_c;                       // <n_c>(strain); empty when not recorded
  TrajectoryFlocs flocs;
  std::vector<double> floc_count, largest_floc, mean_floc;  // per tracked entry
  std::vector<std::string> frame_files;                     // relative to the page
  std::vector<double> frame_strains;
  std::string frames_note;          // why there is no animation, if there is none
};

RunReport read_run(const std::string& file, const std::optional<double>& from_strain) {
  RunReport r;
  r.file = file;
  const TrajectoryReader reader = TrajectoryReader::open(file);
  const Scene scene = parse_scene(reader.scene_text(), file + ":/parameters/scene");
  r.scene_name = scene.name;
  r.description = scene.description;
  r.scene_text = reader.scene_text();
  r.parameters = reader.parameters();
  const AnalysisOptions ao{from_strain ? from_strain : scene.analysis.from_strain,
                           scene.analysis.bin_width, scene.analysis.g_threshold};
  r.analysis = analyze_trajectory(reader, ao);
  if (const auto stored = reader.read_analysis()) {
    const auto seconds = [&](const char* name) -> std::optional<double> {
      const auto it = stored->attributes.find(name);
      if (it == stored->attributes.end()) return std::nullopt;
      if (const auto* s = std::get_if<double>(&it->second)) return *s;
      return std::nullopt;
    };
    // Runs of engines before the total was recorded have only the last process's time.
    const std::optional<double> last = seconds(kRunWallSeconds), total = seconds(kRunWallSecondsTotal);
    r.wall_seconds = total ? total : last;
    if (total && last && *last != *total) r.last_wall_seconds = last;
  }
  const auto names = reader.observable_names();
  if (std::find(names.begin(), names.end(), "contacts_per_fiber") != names.end())
    r.n_c = reader.read_observable("contacts_per_fiber");
  r.flocs = track_trajectory_flocs(reader);
  for (const std::vector<int>& ids : r.flocs.tracking.floc_id) {
    std::map<int, int> size;
    for (const int id : ids)
      if (id >= 0) ++size[id];
    int largest = 0, total = 0;
    for (const auto& [id, n] : size) {
      largest = std::max(largest, n);
      total += n;
    }
    r.floc_count.push_back(double(size.size()));
    r.largest_floc.push_back(double(largest));
    r.mean_floc.push_back(size.empty() ? 0.0 : double(total) / double(size.size()));
  }
  return r;
}

// Draws the frames of run `index` into dir/run<index>/ through `flocsim render`, at most
// max_frames of them evenly spaced, the last always included.
void draw_frames(RunReport& r, int index, const std::filesystem::path& dir, const std::string& size,
                 int max_frames, int threads) {
  const TrajectoryReader reader = TrajectoryReader::open(r.file);
  const std::int64_t frames = reader.frames();
  const std::int64_t stride = std::max<std::int64_t>(1, (frames + max_frames - 1) / max_frames);
  const std::int64_t first = (frames - 1) % stride;  // so that the last frame is drawn
  const std::string sub = fmt::format("run{}", index + 1);
  RenderCommandOptions o;
  o.file = r.file;
  o.frames = fmt::format("{}:{}:{}", first, frames - 1, stride);
  o.out_dir = (dir / sub).string();
  o.size = size;
  o.color = r.flocs.tracking.floc_id.size() == std::size_t(frames) ? "floc" : "fiber";
  o.threads = threads;
  if (render_command(o) != kExitOk) {
    r.frames_note = "this flocsim was built without its renderer, so the frames are not drawn";
    return;
  }
  for (std::int64_t k = first; k < frames; k += stride) {
    r.frame_files.push_back(fmt::format("{}/frame_{:05}.png", sub, k));
    r.frame_strains.push_back(reader.read_frame(k).strain);
  }
}

// A small square in floc `id`'s colour in the frames (empty without the renderer).
std::string swatch(int id) {
#ifdef FLOCSIM_HAVE_RENDER
  const Eigen::Vector3f c = render::palette_color(id);
  auto byte = [](float v) { return int(std::lround(255.0f * std::clamp(v, 0.0f, 1.0f))); };
  return fmt::format("<span class=\"swatch\" style=\"background:rgb({},{},{})\"></span> ",
                     byte(c.x()), byte(c.y()), byte(c.z()));
#else
  (void)id;
  return "";
#endif
}

std::string number(double v, const char* format = "{:.3g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : std::string("—");
}

std::string attribute_text(const AttributeValue& v) {
  return std::visit([](const auto& x) { return fmt::format("{}", x); }, v);
}

std::string verdict_text(bool flocculated) {
  return flocculated ? "<b class=\"floc\">flocculated</b>" : "<b class=\"homog\">homogeneous</b>";
}

std::string spans_text(const std::array<bool, 3>& s) {
  std::string axes;
  for (int a = 0; a < 3; ++a)
    if (s[std::size_t(a)]) axes += std::string(axes.empty() ? "" : ", ") + "xyz"[a];
  return axes.empty() ? "no" : "yes, along " + axes;
}

std::string wall_text(const RunReport& r) {
  if (!r.wall_seconds) return "not recorded";
  if (!r.last_wall_seconds) return fmt::format("{:.1f} s", *r.wall_seconds);
  return fmt::format("{:.1f} s in all ({:.1f} s since the last resume)", *r.wall_seconds,
                     *r.last_wall_seconds);
}

std::string player(const RunReport& r, int index) {
  if (r.frame_files.empty())
    return fmt::format("<p class=\"note\">No animation: {}.</p>\n", html_escape(r.frames_note));
  std::string frames = "[", strains = "[";
  for (std::size_t i = 0; i < r.frame_files.size(); ++i) {
    frames += fmt::format("{}\"{}\"", i ? "," : "", r.frame_files[i]);
    strains += fmt::format("{}{:.6g}", i ? "," : "", r.frame_strains[i]);
  }
  return fmt::format(
      "<div class=\"player\" id=\"player{0}\" data-frames='{1}]' data-strains='{2}]'>\n"
      "<img class=\"frame\" src=\"{3}\" alt=\"frame of {4}\" width=\"480\">\n"
      "<div class=\"controls\"><button type=\"button\" class=\"play\">Play</button>\n"
      "<input type=\"range\" class=\"slider\" min=\"0\" max=\"{5}\" value=\"0\" step=\"1\" "
      "aria-label=\"frame\">\n<span class=\"label\"></span></div>\n</div>\n",
      index + 1, frames, strains, r.frame_files.front(), html_escape(r.file),
      r.frame_files.size() - 1);
}

const char* page_style = R"(body{font-family:sans-serif;max-width:1000px;margin:1em auto;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#f3f3f3}.note{color:#555;font-size:.92em}.floc{color:#a02020}.homog{color:#20609a}
.plots{display:flex;flex-wrap:wrap;gap:10px}.plot{background:#fff;border:1px solid #ddd}
.plot text{font-size:11px;fill:#222}.plot .title{font-size:13px;font-weight:bold}
.plot .frame{fill:none;stroke:#999}.plot .grid{stroke:#eee}.plot .tick{stroke:#999}
.plot .series{stroke-width:1.8;fill:none}.plot .errorbar{stroke-width:1}.plot .threshold{stroke:#999;stroke-dasharray:5 4}
.player{display:inline-block;margin:.5em 1em .5em 0;vertical-align:top}.player img{display:block;border:1px solid #ddd;max-width:100%;height:auto}
.swatch{display:inline-block;width:.9em;height:.9em;border:1px solid #888;vertical-align:middle}
.controls{display:flex;align-items:center;gap:.6em;margin-top:.3em}.slider{flex:1}pre{background:#f6f6f6;padding:.6em;overflow:auto;font-size:.85em}
)";

// Slider and play/pause for every .player: frames and strains come from its data attributes.
const char* page_script = R"(document.querySelectorAll('.player').forEach(function (p) {
  var frames = JSON.parse(p.dataset.frames), strains = JSON.parse(p.dataset.strains);
  var img = p.querySelector('img'), slider = p.querySelector('.slider');
  var label = p.querySelector('.label'), button = p.querySelector('.play'), timer = null;
  function show(i) {
    slider.value = i;
    img.src = frames[i];
    label.textContent = 'frame ' + (i + 1) + ' of ' + frames.length + ', strain ' + strains[i];
  }
  slider.addEventListener('input', function () { show(Number(slider.value)); });
  button.addEventListener('click', function () {
    if (timer) { clearInterval(timer); timer = null; button.textContent = 'Play'; return; }
    button.textContent = 'Pause';
    timer = setInterval(function () { show((Number(slider.value) + 1) % frames.length); }, 200);
  });
  show(0);
});
)";

std::string page(const std::vector<RunReport>& runs, const std::optional<PooledAnalysis>& pooled) {
  const RunReport& first = runs.front();
  std::string h = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>flocsim report: "
      "{0}</title>\n<style>{1}</style></head><body>\n<h1>flocsim run report: {0}</h1>\n",
      html_escape(first.scene_name), page_style);
  if (!first.description.empty()) h += fmt::format("<p>{}</p>\n", html_escape(first.description));
  h += R"(<p class="note">What this page shows: a simulation of flexible fibers suspended in a
liquid that is sheared (flow along x, velocity changing along z, vorticity along y), in a periodic
box whose top and bottom images slide past each other (Lees–Edwards). Fibers that touch form
<i>flocs</i>. Strain is the shear applied so far (time in units of 1/shear rate). The verdict asks
whether fiber centres crowd together: g(0.01L) is how many more fiber-centre pairs lie within
1% of a fiber length L than an ideal gas of the same density would have; the run counts as
flocculated when it is at least the threshold (3).</p>
)";

  // Verdict table.
  h += "<h2>Verdict</h2>\n<table><tr><th>run</th><th>verdict</th><th>g(0.01L)</th><th>&lt;n_c&gt; "
       "(contacts per fiber)</th><th>eta_sp</th><th>flocs at the end (fibers each)</th>"
       "<th>largest floc spans the box</th><th>window (strain)</th><th>wall time</th></tr>\n";
  for (const RunReport& r : runs) {
    const TrajectoryAnalysis& a = r.analysis;
    std::string sizes;
    for (std::size_t i = 0; i < a.floc_sizes.size() && i < 12; ++i)
      sizes += fmt::format("{}{}", i ? " " : "", a.floc_sizes[i]);
    if (a.floc_sizes.size() > 12) sizes += " …";
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{} ± {} (from {} pairs; ideal gas {:.2g})</td><td>{} ({})</td>"
        "<td>{}</td><td>{} ({})</td><td>{}</td><td>{:g} – {:g} ({} frames)</td><td>{}</td></tr>\n",
        html_escape(r.file), verdict_text(a.flocculated), number(a.g_001L), number(a.g.g_error.front()),
        a.g.pairs.front(), a.g.ideal_pairs.front(), number(a.n_c),
        a.n_c_plateau.steady ? "steady" : "not steady yet", a.eta_sp ? number(*a.eta_sp) : "—",
        a.floc_sizes.size(), sizes.empty() ? "none" : sizes, spans_text(a.largest_floc_spans),
        a.from_strain, a.to_strain, a.frames,
        wall_text(r));
  }
  if (pooled)
    h += fmt::format("<tr><th>pooled ({} realisations)</th><td>{}</td><td>{} ± {}</td><td>{} ({})</td>"
                     "<td>{}</td><td colspan=\"4\" class=\"note\">g(r) pooled over every run's pairs; "
                     "the error is the spread between the runs</td></tr>\n",
                     pooled->runs.size(), verdict_text(pooled->flocculated), number(pooled->g_001L),
                     number(pooled->g_001L_error), number(pooled->n_c),
                     pooled->steady ? "steady" : "not steady yet",
                     pooled->eta_sp ? number(*pooled->eta_sp) : "—");
  h += "</table>\n";
  if (pooled)
    h += "<p class=\"note\">Several runs of the same suspension that differ only in their random "
         "seed: the pooled verdict is the one to trust, since a single small box holds few "
         "arrangements of fibers.</p>\n";

  // Animations.
  h += "<h2>Frames</h2>\n<p class=\"note\">Drag the slider or press Play. Each colour is one floc, "
       "followed from frame to frame by the fibers it keeps, so a floc keeps its colour while it "
       "lives; grey fibers touch no other fiber. The black lines are the edges of the periodic "
       "box.</p>\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (runs.size() > 1) h += fmt::format("<h3>{}</h3>\n", html_escape(runs[i].file));
    h += player(runs[i], int(i));
  }

  // Plots.
  std::vector<PlotSeries> g, n_c, count, largest;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunReport& r = runs[i];
    const std::string name = runs.size() > 1 ? fmt::format("run {}", i + 1) : "";
    const std::string color = series_colors[i % 6];
    g.push_back({name, r.analysis.g.r_over_L, r.analysis.g.g, r.analysis.g.g_error, color});
    std::vector<double> n_c_strain = r.n_c.time, n_c_value = r.n_c.values;
    n_c.push_back({name, n_c_strain, n_c_value, {}, color});
    count.push_back({name, r.flocs.strain, r.floc_count, {}, color});
    largest.push_back({name, r.flocs.strain, r.largest_floc, {}, color});
  }
  if (pooled) g.push_back({"pooled", pooled->g.r_over_L, pooled->g.g, pooled->g.g_error, "#000000"});
  h += "<h2>Plots</h2>\n<div class=\"plots\">\n";
  h += svg_plot("pair distribution g(r) over the window", "r / L (centre distance over fiber length)",
                "g(r)", g, {{first.analysis.g_threshold, "flocculation threshold"}, {1.0, "ideal gas"}});
  h += svg_plot("contacts per fiber <n_c>", "strain", "<n_c>", n_c);
  h += svg_plot("number of flocs", "strain", "flocs (2 or more fibers)", count);
  h += svg_plot("largest floc", "strain", "fibers in the largest floc", largest);
  h += "</div>\n<p class=\"note\">g(r): bars are one standard error. The verdict reads the first "
       "bin, r = 0.01 L.</p>\n";

  // Floc events.
  h += "<h2>Floc events</h2>\n<p class=\"note\">Between consecutive frames a floc is <i>born</i> "
       "(its fibers touched no other before), <i>dies</i> (all its fibers come apart), two or more "
       "<i>merge</i> (the one that gave most fibers keeps its id) or one <i>splits</i> (the piece "
       "with most of its fibers keeps its id). The square beside each id is its colour in the frames.</p>\n";
  for (const RunReport& r : runs) {
    const auto& t = r.flocs.tracking;
    std::map<std::string, int> kinds;
    for (const FlocEvent& e : t.events) ++kinds[to_string(e.kind)];
    h += fmt::format("<p>{}: {} flocs seen, {} births, {} deaths, {} merges, {} splits.</p>\n",
                     html_escape(r.file), t.lifetimes.size(), kinds["birth"], kinds["death"],
                     kinds["merge"], kinds["split"]);
    std::vector<FlocLifetime> longest = t.lifetimes;
    std::sort(longest.begin(), longest.end(), [](const FlocLifetime& a, const FlocLifetime& b) {
      return a.lifetime() != b.lifetime() ? a.lifetime() > b.lifetime() : a.id < b.id;
    });
    h += "<table><tr><th>floc id</th><th>born at strain</th><th>last seen at strain</th>"
         "<th>lifetime (strain)</th><th>most fibers</th></tr>\n";
    for (std::size_t i = 0; i < longest.size() && i < 10; ++i)
      h += fmt::format("<tr><td>{}{}</td><td>{:g}</td><td>{:g}{}</td><td>{:g}</td><td>{}</td></tr>\n",
                       swatch(longest[i].id), longest[i].id, longest[i].born_strain, longest[i].last_strain,
                       longest[i].alive_at_end ? " (alive at the end)" : "", longest[i].lifetime(),
                       longest[i].max_size);
    h += "</table>\n<details><summary>every event</summary><table><tr><th>strain</th><th>event</th>"
         "<th>flocs before</th><th>flocs after</th></tr>\n";
    auto ids = [](const std::vector<int>& v) {
      std::string s;
      for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
      return s.empty() ? std::string("—") : s;
    };
    for (const FlocEvent& e : t.events)
      h += fmt::format("<tr><td>{:g}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", e.strain,
                       to_string(e.kind), ids(e.from), ids(e.to));
    h += "</table></details>\n";
  }

  // Parameters.
  h += "<h2>Parameters</h2>\n";
  const char* key_names[] = {"fibers", "segments_per_fiber", "aspect_ratio", "box_side", "stiffness",
                             "mu_stat", "theta_eq", "phi_eq", "strain", "dt", "seed"};
  h += "<table><tr><th>parameter</th>";
  for (const RunReport& r : runs) h += fmt::format("<th>{}</th>", html_escape(r.file));
  h += "</tr>\n";
  for (const char* key : key_names) {
    if (!first.parameters.count(key)) continue;
    h += fmt::format("<tr><td>{}</td>", key);
    for (const RunReport& r : runs) {
      const auto it = r.parameters.find(key);
      h += fmt::format("<td>{}</td>", it == r.parameters.end() ? "—" : html_escape(attribute_text(it->second)));
    }
    h += "</tr>\n";
  }
  h += "</table>\n<details><summary>every parameter and derived quantity</summary><table>\n";
  for (const auto& [name, value] : first.parameters)
    h += fmt::format("<tr><td>{}</td><td>{}</td></tr>\n", html_escape(name),
                     html_escape(attribute_text(value)));
  h += fmt::format("</table></details>\n<details><summary>the scene file</summary><pre>{}</pre>"
                   "</details>\n", html_escape(first.scene_text));
  h += "<p class=\"note\">Made by <code>flocsim report</code>. The page needs no network: "
       "frames are the PNG files beside it, plots are drawn inline.</p>\n";
  h += fmt::format("<script>\n{}</script>\n</body></html>\n", page_script);
  return h;
}

}  // namespace

int report_command(const ReportOptions& o) {
  std::vector<RunReport> runs;
  for (const std::string& file : o.files) {
    try {
      runs.push_back(read_run(file, o.from_strain));
    } catch (const TrajectoryError& e) {
      fmt::print(stderr, "flocsim report: {}: {}\n", file, e.what());
      return kExitBadInput;
    }
  }
  std::optional<PooledAnalysis> pooled;
  if (runs.size() > 1) {
    std::vector<TrajectoryAnalysis> analyses;
    std::vector<std::map<std::string, AttributeValue>> parameters;
    for (const RunReport& r : runs) {
      analyses.push_back(r.analysis);
      parameters.push_back(r.parameters);
    }
    try {
      pooled = pool_analyses(o.files, parameters, std::move(analyses));
    } catch (const TrajectoryError& e) {
      fmt::print(stderr, "flocsim report: {}\n", e.what());
      return kExitBadInput;
    }
  }
  const std::filesystem::path dir(o.out_dir);
  std::filesystem::create_directories(dir);
  for (std::size_t i = 0; i < runs.size(); ++i)
    draw_frames(runs[i], int(i), dir, o.size, o.max_frames, o.threads);
  const std::filesystem::path index = dir / "index.html";
  std::ofstream(index) << page(runs, pooled);
  fmt::print("flocsim report: {} (open it in a browser)\n", index.string());
  return kExitOk;
}

}  // namespace flocsim::app
