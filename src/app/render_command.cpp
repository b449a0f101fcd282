// `flocsim render` and the end-of-run snapshots: trajectory frames -> PNG (and MP4).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>

#include <fmt/format.h>

#include "app/commands.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "analysis/trajectory_flocs.h"
#include "metrics/floc_unwrap.h"

#ifdef FLOCSIM_HAVE_RENDER
#include "render/contact_sheet.h"
#include "render/panel.h"
#include "render/png.h"
#include "render/renderer.h"
#endif

namespace flocsim::app {

namespace {

struct FrameRange {
  std::int64_t first, last, stride;  // inclusive
};

FrameRange parse_frames(const std::string& spec, std::int64_t frames) {
  if (spec == "last") return {frames - 1, frames - 1, 1};
  if (spec == "all") return {0, frames - 1, 1};
  std::int64_t a = 0, b = frames - 1, s = 1;
  const auto p1 = spec.find(':');
  try {
    if (p1 == std::string::npos) {
      a = b = std::stoll(spec);
    } else {
      const auto p2 = spec.find(':', p1 + 1);
      if (p1 > 0) a = std::stoll(spec.substr(0, p1));
      const std::string bs = spec.substr(p1 + 1, p2 == std::string::npos ? std::string::npos : p2 - p1 - 1);
      if (!bs.empty()) b = std::stoll(bs);
      if (p2 != std::string::npos) s = std::stoll(spec.substr(p2 + 1));
    }
  } catch (const std::exception&) {
    throw std::invalid_argument("--frames " + spec + ": expected last, all, N or A:B:S");
  }
  if (a < 0) a += frames;
  if (b < 0) b += frames;
  if (s < 1 || a < 0 || b >= frames || a > b)
    throw std::invalid_argument(fmt::format(
        "--frames {}: the trajectory has frames 0..{}; A:B:S needs 0 <= A <= B < {} and S >= 1",
        spec, frames - 1, frames));
  return {a, b, s};
}

}  // namespace

#ifdef FLOCSIM_HAVE_RENDER

namespace {

render::View view_of(const std::string& v) {
  if (v == "flow-gradient") return render::View::flow_gradient;
  if (v == "flow-vorticity") return render::View::flow_vorticity;
  return render::View::iso;
}

render::ColorMode color_of(const std::string& c) {
  if (c == "floc") return render::ColorMode::per_floc;
  if (c == "single") return render::ColorMode::single;
  return render::ColorMode::per_fiber;
}

// How frames are drawn beyond RenderOptions: the three views at once, whole flocs.
struct DrawStyle {
  bool panel = false;        // iso, flow-gradient and flow-vorticity side by side
  bool whole_flocs = false;  // each floc moved by box images to be contiguous (floc_unwrap.h)
};

// "x, z" for the axes along which a floc spans.
std::string axes_text(const std::array<bool, 3>& spans) {
  std::string s;
  for (int a = 0; a < 3; ++a)
    if (spans[std::size_t(a)]) s += std::string(s.empty() ? "" : ", ") + "xyz"[a];
  return s;
}

// One trajectory opened for drawing: its scene, parameters, stored g(0.01L) and, when colours
// or captions name flocs, their identities tracked over the whole run (so a floc keeps its
// colour while it lives, whichever frames are drawn).
struct DrawableTrajectory {
  explicit DrawableTrajectory(const std::string& file, bool track = false)
      : reader(TrajectoryReader::open(file)),
        scene(parse_scene(reader.scene_text(), file + ":/parameters/scene")),
        P(make_params(scene.model)) {
    if (reader.frames() == 0) throw std::invalid_argument(file + " holds no frames");
    if (track) flocs = track_trajectory_flocs(reader);
    if (const auto analysis = reader.read_analysis()) {
      const auto it = analysis->attributes.find("g_001L");
      if (it != analysis->attributes.end())
        if (const auto* g = std::get_if<double>(&it->second)) g_001L = *g;
    }
  }

  // Frame k with its caption (scene name, strain, S_eff, mu_stat, theta_eq, phi_eq, g(0.01L)).
  render::Image draw(render::Renderer& renderer, const render::RenderOptions& ro, std::int64_t k,
                     const DrawStyle& style = {}) const {
    return draw(renderer, prepare(ro, k, style), style);
  }

  // What drawing frame k needs, read and computed without the renderer (so that it can run on
  // another thread while the previous frame is drawn).
  struct Prepared {
    render::Frame frame;
    render::RenderOptions options;
  };
  Prepared prepare(render::RenderOptions ro, std::int64_t k, const DrawStyle& style) const {
    const Frame f = reader.read_frame(k);
    render::Frame rf;
    rf.position = f.r;
    rf.orientation = f.q;
    rf.fiber_index.assign(reader.fiber_index().begin(), reader.fiber_index().end());
    rf.box_edges = Vec3::Constant(f.box.side);
    rf.le_offset = f.box.offset;
    rf.segment_half_length = P.l;
    rf.floc_id.assign(f.floc_id.begin(), f.floc_id.end());
    std::vector<int> tracked;
    if (flocs) tracked = flocs->ids_at_frame(k);
    if (!tracked.empty()) rf.floc_id = tracked;
    std::vector<std::string> floc_lines;
    if (style.whole_flocs) floc_lines = unwrap(f, tracked, rf);
    ro.fit_contents = style.whole_flocs;
    ro.caption = {
        fmt::format("{}   strain {:.1f}", scene.name, f.strain),
        fmt::format("S_eff {:g}   mu_stat {:g}   theta_eq {:g}   phi_eq {:g}", P.spec.stiffness,
                    P.spec.mu_stat, P.spec.theta_eq, P.spec.phi_eq)};
    if (g_001L && k == reader.frames() - 1)
      ro.caption.push_back(fmt::format("g(0.01L) = {:.2f}", *g_001L));
    ro.caption.insert(ro.caption.end(), floc_lines.begin(), floc_lines.end());
    return {std::move(rf), std::move(ro)};
  }

  static render::Image draw(render::Renderer& renderer, const Prepared& p, const DrawStyle& style) {
    return style.panel ? render::render_panel(renderer, p.frame, p.options)
                       : renderer.render(p.frame, p.options);
  }

  // Moves every floc of frame f whole (by box images) in rf; the caption lines that say so, and
  // which flocs span the box and stay wrapped. Flocs are named by tracked id where known.
  std::vector<std::string> unwrap(const Frame& f, const std::vector<int>& tracked,
                                  render::Frame& rf) const {
    State s;
    s.segments_per_fiber = reader.segments_per_fiber();
    s.r = f.r;
    s.q = f.q;
    const FlocUnwrap u = unwrap_flocs(P, s, f.box);
    for (std::size_t i = 0; i < rf.position.size(); ++i)
      rf.position[i] += u.shift[std::size_t(rf.fiber_index[i])];
    if (rf.floc_id.empty()) rf.floc_id = u.floc_of_fiber;  // a frame stored without floc ids
    std::vector<std::string> lines{"whole flocs: each moved by box images, box drawn for reference"};
    for (std::size_t floc = 0; floc < u.spans.size(); ++floc) {
      if (!u.floc_spans(int(floc))) continue;
      int name = int(floc);
      for (std::size_t fiber = 0; fiber < u.floc_of_fiber.size(); ++fiber)
        if (u.floc_of_fiber[fiber] == int(floc) && fiber < tracked.size() && tracked[fiber] >= 0) {
          name = tracked[fiber];
          break;
        }
      lines.push_back(fmt::format("floc {} spans the box along {}: drawn wrapped", name,
                                  axes_text(u.spans[floc])));
    }
    return lines;
  }

  TrajectoryReader reader;
  Scene scene;
  Params P;
  std::optional<double> g_001L;
  std::optional<TrajectoryFlocs> flocs;
};

render::RenderOptions options_of(int width, int height, const std::string& view,
                                 const std::string& color, bool periodic_images) {
  render::RenderOptions ro;
  ro.width = width;
  ro.height = height;
  ro.view = view_of(view);
  ro.color = color_of(color);
  ro.periodic_images = periodic_images;
  return ro;
}

// Renders the frames of `file` selected by `frames` into `out_dir`/frame_NNNNN.png.
std::vector<std::string> render_frames(const std::string& file, const std::string& frames,
                                       const std::string& out_dir, int width, int height,
                                       const std::string& view, const std::string& color,
                                       bool periodic_images, int threads, bool whole_flocs = false) {
  const DrawStyle style{view == "panel", whole_flocs};
  const DrawableTrajectory t(file, color == "floc" || whole_flocs);
  const FrameRange range = parse_frames(frames, t.reader.frames());
  std::filesystem::create_directories(out_dir);
  render::Renderer renderer(threads);
  const render::RenderOptions ro = options_of(width, height, view, color, periodic_images);
  std::vector<std::string> written;
  // A pipeline: while frame k is drawn here (the GL context lives on this thread), frame k + S
  // is read (and unwrapped) on one worker and frame k - S encoded to PNG on another. HDF5 is
  // only ever called from one thread at a time: the reader's worker, or this thread before and
  // after it.
  const std::int64_t count = (range.last - range.first) / range.stride + 1;
  const bool tty = isatty(fileno(stderr)) != 0 && count > 1;
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  auto prepare = [&](std::int64_t k) { return t.prepare(ro, k, style); };
  std::future<DrawableTrajectory::Prepared> next = std::async(std::launch::async, prepare, range.first);
  std::future<void> encoding;
  for (std::int64_t i = 0; i < count; ++i) {
    const std::int64_t k = range.first + i * range.stride;
    DrawableTrajectory::Prepared current = next.get();
    if (i + 1 < count) next = std::async(std::launch::async, prepare, k + range.stride);
    render::Image image = DrawableTrajectory::draw(renderer, current, style);
    if (encoding.valid()) encoding.get();  // rethrows a failed write
    const std::string path = fmt::format("{}/frame_{:05}.png", out_dir, k);
    encoding = std::async(std::launch::async,
                          [path, image = std::move(image)] { render::write_png(path, image); });
    written.push_back(path);
    if (tty) {
      const double elapsed = std::chrono::duration<double>(clock::now() - t_start).count();
      const double fps = double(i + 1) / std::max(elapsed, 1e-9);
      fmt::print(stderr, "\r  frame {} / {}  ({:.1f} frames/s, ETA {:.0f} s)   ", i + 1, count, fps,
                 double(count - i - 1) / fps);
    }
  }
  if (encoding.valid()) encoding.get();
  if (tty) fmt::print(stderr, "\n");
  return written;
}

bool parse_size(const std::string& s, int& w, int& h) {
  const auto x = s.find('x');
  if (x == std::string::npos) return false;
  try {
    w = std::stoi(s.substr(0, x));
    h = std::stoi(s.substr(x + 1));
  } catch (const std::exception&) {
    return false;
  }
  return w >= 16 && h >= 16 && w <= 8192 && h <= 8192;
}

}  // namespace

int render_command(const RenderCommandOptions& o) {
  int w = 0, h = 0;
  if (!parse_size(o.size, w, h)) {
    fmt::print(stderr, "flocsim render: --size {}: expected WxH with 16 <= W, H <= 8192\n", o.size);
    return kExitBadInput;
  }
  if (o.mp4 && std::system("command -v ffmpeg > /dev/null 2>&1") != 0) {
    fmt::print(stderr, "flocsim render: --mp4 needs ffmpeg on PATH (Debian: apt-get install ffmpeg)\n");
    return kExitBadInput;
  }
  const std::string dir = o.out_dir.empty()
                              ? std::filesystem::path(o.file).replace_extension("").string() + "_frames"
                              : o.out_dir;
  std::vector<std::string> written;
  try {
    written = render_frames(o.file, o.frames, dir, w, h, o.view, o.color, o.periodic_images,
                            o.threads, o.whole_flocs);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "flocsim render: {}\n", e.what());
    return kExitBadInput;
  }
  fmt::print("flocsim render: {} frame{} in {}/\n", written.size(), written.size() == 1 ? "" : "s", dir);
  if (o.mp4) {
    const std::string cmd = fmt::format(
        "ffmpeg -loglevel error -y -framerate 25 -pattern_type glob -i '{}/frame_*.png' "
        "-c:v libx264 -pix_fmt yuv420p '{}/frames.mp4'", dir, dir);
    if (std::system(cmd.c_str()) != 0) {
      fmt::print(stderr, "flocsim render: ffmpeg failed: {}\n", cmd);
      return kExitRunFailure;
    }
    fmt::print("flocsim render: {}/frames.mp4\n", dir);
  }
  return kExitOk;
}

int sheet_command(const SheetOptions& o) {
  int w = 0, h = 0;
  if (!parse_size(o.size, w, h)) {
    fmt::print(stderr, "flocsim sheet: --size {}: expected WxH with 16 <= W, H <= 8192\n", o.size);
    return kExitBadInput;
  }
  if (!o.labels.empty() && o.labels.size() != o.files.size()) {
    fmt::print(stderr, "flocsim sheet: {} labels for {} files\n", o.labels.size(), o.files.size());
    return kExitBadInput;
  }
  render::Renderer renderer(o.threads);
  const render::RenderOptions ro = options_of(w, h, o.view, o.color, false);
  std::vector<render::Image> panels;
  std::vector<std::string> labels = o.labels;
  for (const std::string& file : o.files) {
    const DrawableTrajectory t(file, o.color == "floc");
    panels.push_back(t.draw(renderer, ro, t.reader.frames() - 1, {o.view == "panel", false}));
    if (o.labels.empty()) labels.push_back(t.scene.name);
  }
  render::write_png(o.out, render::contact_sheet(panels, labels, o.columns));
  fmt::print("flocsim sheet: {} panels in {}\n", panels.size(), o.out);
  return kExitOk;
}

int render_snapshots(const std::string& file, const std::string& frames, const std::string& out_dir,
                     int width, int height, const std::string& view, const std::string& color) {
  const auto written = render_frames(file, frames, out_dir, width, height, view, color, false, 1);
  fmt::print("  snapshots     {} in {}/\n", written.size(), out_dir);
  return kExitOk;
}

#else

int render_command(const RenderCommandOptions&) {
  fmt::print(stderr, "flocsim render: this build has no renderer (configure with FLOCSIM_BUILD_RENDER=ON)\n");
  return kExitBadInput;
}

int sheet_command(const SheetOptions&) {
  fmt::print(stderr, "flocsim sheet: this build has no renderer (configure with FLOCSIM_BUILD_RENDER=ON)\n");
  return kExitBadInput;
}

int render_snapshots(const std::string&, const std::string&, const std::string&, int, int,
                     const std::string&, const std::string&) {
  fmt::print("  snapshots     skipped: this build has no renderer\n");
  return kExitOk;
}

#endif

}  // namespace flocsim::app
