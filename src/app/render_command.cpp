// `flocsim render` and the end-of-run snapshots: trajectory frames -> PNG (and MP4).
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <new>
#include <thread>

#include <fmt/format.h>

#include "app/commands.h"
#include "io/h5md.h"
#include "io/scene.h"
#include "analysis/trajectory_flocs.h"
#include "metrics/floc_unwrap.h"
#include "metrics/pair_distribution.h"

#ifdef FLOCSIM_HAVE_RENDER
#include "render/contact_sheet.h"
#include "render/panel.h"
#include "render/png.h"
#include "render/renderer.h"
#endif

namespace flocsim::app {

#ifdef FLOCSIM_HAVE_RENDER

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


// "0,10,20" or "0:80:10" or both mixed: frame indices in the order given.
std::vector<std::int64_t> parse_frame_list(const std::string& spec, std::int64_t frames) {
  std::vector<std::int64_t> out;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = spec.find(',', start);
    const std::string item =
        spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw std::invalid_argument("--frames " + spec + ": an empty entry");
    const FrameRange r = parse_frames(item, frames);
    for (std::int64_t k = r.first; k <= r.last; k += r.stride) out.push_back(k);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

render::View view_of(const std::string& v) {
  if (v == "flow-gradient") return render::View::flow_gradient;
  if (v == "flow-vorticity") return render::View::flow_vorticity;
  return render::View::iso;
}

render::ColorMode color_of(const std::string& c) {
  if (c == "floc") return render::ColorMode::per_floc;
  if (c == "single") return render::ColorMode::single;
  if (c == "class") return render::ColorMode::per_class;
  return render::ColorMode::per_fiber;
}

// "N_seg 3 / 7, S_eff 0.39 / 0.013, theta_eq 0.8" for a polydisperse run's caption: each
// quantity once if the classes share it.
std::string class_caption(const Params& P) {
  const auto list = [&](const char* name, auto value) {
    std::string out = name;
    bool same = true;
    for (const FiberClass& c : P.classes) same = same && value(c) == value(P.classes[0]);
    for (std::size_t k = 0; k < (same ? 1 : P.classes.size()); ++k)
      out += fmt::format("{}{:.2g}", k ? " / " : " ", value(P.classes[k]));
    return out;
  };
  return list("N_seg", [](const FiberClass& c) { return double(c.N_seg); }) + ", " +
         list("S_eff", [](const FiberClass& c) { return c.stiffness; }) + ", " +
         list("theta_eq", [](const FiberClass& c) { return c.theta_eq; }) + ", " +
         list("phi_eq", [](const FiberClass& c) { return c.phi_eq; });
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
  explicit DrawableTrajectory(const std::string& file, bool track = false, double trailing_g = 0.0)
      : reader(TrajectoryReader::open(file)),
        scene(parse_scene(reader.scene_text(), file + ":/parameters/scene")),
        P(make_params(scene.model)),
        g_window(trailing_g) {
    if (reader.frames() == 0) throw std::invalid_argument(file + " holds no frames");
    if (track) flocs = track_trajectory_flocs(reader);
    if (const auto analysis = reader.read_analysis()) {
      const auto it = analysis->attributes.find("g_001L");
      if (it != analysis->attributes.end())
        if (const auto* g = std::get_if<double>(&it->second)) g_001L = *g;
    }
    if (g_window > 0.0 && reader.fibers() >= 2) count_frame_pairs();
  }

  // Per frame, the centre pairs below 0.02 L (the first bin of g) and in 0.02-0.2 L with their
  // ideal-gas counts, so that a caption can pool them over a trailing window of strain: one
  // frame's first bin holds a fraction of a pair at N = 160, so one frame alone says nothing.
  void count_frame_pairs() {
    State s;
    s.set_fiber_lengths(reader.fiber_lengths());
    for (std::int64_t k = 0; k < reader.frames(); ++k) {
      const Frame f = reader.read_frame(k);
      s.r = f.r;
      const std::vector<Vec3> centres = fiber_centers(s);
      frame_strain.push_back(f.strain);
      first_bin_pairs.push_back(centre_pairs_in_band(centres, f.box, 0.0, 0.02 * P.L));
      band_pairs.push_back(centre_pairs_in_band(centres, f.box, 0.02 * P.L, 0.2 * P.L));
    }
  }

  // "g(0.01L) 3.41, g(0.02-0.2L) 1.85 over strain 400-450 (11 frames)" for frame k.
  std::string trailing_g_caption(std::int64_t k) const {
    const auto i = static_cast<std::size_t>(k);
    const TrailingBand first = trailing_band(frame_strain, first_bin_pairs, i, g_window);
    const TrailingBand band = trailing_band(frame_strain, band_pairs, i, g_window);
    return fmt::format("g(0.01L) {:.2f}, g(0.02-0.2L) {:.2f} over strain {:.0f}-{:.0f} ({} frame{})",
                       double(first.pooled.pairs) / first.pooled.ideal,
                       double(band.pooled.pairs) / band.pooled.ideal, first.from_strain,
                       frame_strain[i], first.frames, first.frames == 1 ? "" : "s");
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
    if (P.polydisperse()) rf.fiber_class = P.fiber_class;
    std::vector<int> tracked;
    if (flocs) tracked = flocs->ids_at_frame(k);
    if (!tracked.empty()) rf.floc_id = tracked;
    std::vector<std::string> floc_lines;
    if (style.whole_flocs) floc_lines = unwrap(f, tracked, rf);
    ro.fit_contents = style.whole_flocs;
    ro.caption = {
        fmt::format("{}   strain {:.1f}", scene.name, f.strain),
        P.polydisperse()
            ? fmt::format("{}   mu_stat {:g}", class_caption(P), P.spec.mu_stat)
            : fmt::format("S_eff {:g}   mu_stat {:g}   theta_eq {:g}   phi_eq {:g}",
                          P.spec.stiffness, P.spec.mu_stat, P.spec.theta_eq, P.spec.phi_eq)};
    if (!frame_strain.empty())
      ro.caption.push_back(trailing_g_caption(k));
    else if (g_001L && k == reader.frames() - 1)
      ro.caption.push_back(fmt::format("g(0.01L) = {:.2f}", *g_001L));
    if (ro.color == render::ColorMode::per_class && P.polydisperse()) {
      std::string legend;
      for (std::size_t c = 0; c < P.classes.size(); ++c)
        legend += fmt::format("{}N_seg {} {}", c ? ", " : "colour by class: ",
                              P.classes[c].N_seg, render::class_color_name(int(c)));
      ro.caption.push_back(legend);
    }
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
    s.set_fiber_lengths(reader.fiber_lengths());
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
  double g_window = 0.0;
  // Per frame, for the trailing g of the captions; empty unless g_window > 0.
  std::vector<double> frame_strain;
  std::vector<BandPairs> first_bin_pairs, band_pairs;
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

// A count of frames drawn, shared by the processes of one `flocsim render` (an anonymous shared
// mapping made before they fork).
class SharedCount {
 public:
  SharedCount() {
    void* p = mmap(nullptr, sizeof(std::atomic<std::int64_t>), PROT_READ | PROT_WRITE,
                   MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::runtime_error("mmap of the shared frame count failed");
    count_ = new (p) std::atomic<std::int64_t>(0);
  }
  ~SharedCount() { munmap(count_, sizeof(std::atomic<std::int64_t>)); }
  SharedCount(const SharedCount&) = delete;
  SharedCount& operator=(const SharedCount&) = delete;
  void add() { count_->fetch_add(1, std::memory_order_relaxed); }
  std::int64_t get() const { return count_->load(std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t>* count_;
};

// The worker processes of one render; those still running when it is destroyed (the first
// process failed) are stopped and reaped.
class WorkerProcesses {
 public:
  ~WorkerProcesses() {
    for (const pid_t pid : pids_) kill(pid, SIGTERM);
    for (const pid_t pid : pids_) waitpid(pid, nullptr, 0);
  }
  void add(pid_t pid) { pids_.push_back(pid); }
  // Waits for every worker; the number of them that failed.
  int wait_all() {
    int failed = 0;
    for (const pid_t pid : pids_) {
      int status = 0;
      if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        ++failed;
    }
    pids_.clear();
    return failed;
  }

 private:
  std::vector<pid_t> pids_;
};

// Renders the frames of `file` selected by `frames` into `out_dir`/frame_NNNNN.png. With
// `processes` > 1 the frames are drawn side by side: the i-th frame of the range by process
// i mod `processes`, each with its own renderer of `threads` llvmpipe threads. llvmpipe has one
// rasteriser per process, and on two cores two processes drawing alternate frames on one thread
// each beat one process drawing each frame on two (bench/README.md). The processes fork after the
// trajectory is read and its flocs tracked, before any OpenGL context or thread exists; each
// reads its frames through the inherited read-only file (HDF5's sec2 driver reads with pread).
std::vector<std::string> render_frames(const std::string& file, const std::string& frames,
                                       const std::string& out_dir, int width, int height,
                                       const std::string& view, const std::string& color,
                                       bool periodic_images, int threads, int processes,
                                       bool whole_flocs = false, double g_window = 0.0) {
  const DrawStyle style{view == "panel", whole_flocs};
  const DrawableTrajectory t(file, color == "floc" || whole_flocs, g_window);
  const FrameRange range = parse_frames(frames, t.reader.frames());
  std::filesystem::create_directories(out_dir);
  const render::RenderOptions ro = options_of(width, height, view, color, periodic_images);
  const std::int64_t count = (range.last - range.first) / range.stride + 1;
  std::vector<std::string> written;
  for (std::int64_t i = 0; i < count; ++i)
    written.push_back(fmt::format("{}/frame_{:05}.png", out_dir, range.first + i * range.stride));
  const int process_count = int(std::clamp<std::int64_t>(processes, 1, count));
  const render::PngEncoding png = count > 1 ? render::PngEncoding::fast : render::PngEncoding::small;
  const bool tty = isatty(fileno(stderr)) != 0 && count > 1;
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  SharedCount drawn;
  auto print_progress = [&] {
    const std::int64_t done = drawn.get();
    const double elapsed = std::chrono::duration<double>(clock::now() - t_start).count();
    const double fps = double(done) / std::max(elapsed, 1e-9);
    fmt::print(stderr, "\r  frame {} / {}  ({:.1f} frames/s, ETA {:.0f} s)   ", done, count, fps,
               fps > 0.0 ? double(count - done) / fps : 0.0);
  };

  // Draws frames shard, shard + process_count, ...: while frame k is drawn here (the GL context
  // lives on this thread), the next is read (and unwrapped) on one worker thread and the
  // previous encoded to PNG on another. HDF5 is only ever called from one thread at a time: the
  // reader's worker, or this thread before and after it.
  auto draw_shard = [&](int shard) {
    render::Renderer renderer(threads);
    auto prepare = [&](std::int64_t i) { return t.prepare(ro, range.first + i * range.stride, style); };
    std::future<DrawableTrajectory::Prepared> next = std::async(std::launch::async, prepare, shard);
    std::future<void> encoding;
    for (std::int64_t i = shard; i < count; i += process_count) {
      DrawableTrajectory::Prepared current = next.get();
      if (i + process_count < count) next = std::async(std::launch::async, prepare, i + process_count);
      render::Image image = DrawableTrajectory::draw(renderer, current, style);
      if (encoding.valid()) encoding.get();  // rethrows a failed write
      encoding = std::async(std::launch::async, [&drawn, png, path = written[std::size_t(i)],
                                                 image = std::move(image)] {
        render::write_png(path, image, png);
        drawn.add();
      });
      if (tty && shard == 0) print_progress();
    }
    if (encoding.valid()) encoding.get();
  };

  WorkerProcesses workers;
  std::fflush(stdout);
  std::fflush(stderr);
  for (int shard = 1; shard < process_count; ++shard) {
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork of a renderer process failed");
    if (pid == 0) {
      int status = 0;
      try {
        draw_shard(shard);
      } catch (const std::exception& e) {
        fmt::print(stderr, "flocsim render: renderer process {} of {}: {}\n", shard + 1,
                   process_count, e.what());
        status = 1;
      }
      std::fflush(stderr);
      _exit(status);  // no destructors or exit handlers of the parent's state
    }
    workers.add(pid);
  }
  draw_shard(0);
  const int failed = workers.wait_all();
  if (tty) {
    print_progress();
    fmt::print(stderr, "\n");
  }
  if (failed > 0)
    throw std::runtime_error(fmt::format("{} of {} renderer processes failed (their messages above)",
                                         failed, process_count));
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
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    const int processes = o.processes > 0 ? o.processes : std::max(1, cores / o.threads);
    written = render_frames(o.file, o.frames, dir, w, h, o.view, o.color, o.periodic_images,
                            o.threads, processes, o.whole_flocs, o.g_window);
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
  const render::RenderOptions ro = options_of(w, h, o.view, o.color, false);
  const DrawStyle style{o.view == "panel", false};
  std::vector<render::Image> panels;
  std::vector<std::string> labels = o.labels;
  if (!o.frames.empty()) {
    if (o.files.size() != 1) {
      fmt::print(stderr, "flocsim sheet: --frames draws frames of one trajectory; {} given\n",
                 o.files.size());
      return kExitBadInput;
    }
    try {
      const DrawableTrajectory t(o.files[0], o.color == "floc", o.g_window);
      const std::vector<std::int64_t> frames = parse_frame_list(o.frames, t.reader.frames());
      if (!o.labels.empty() && o.labels.size() != frames.size()) {
        fmt::print(stderr, "flocsim sheet: {} labels for {} frames\n", o.labels.size(), frames.size());
        return kExitBadInput;
      }
      render::Renderer renderer(o.threads);
      for (const std::int64_t k : frames) {
        panels.push_back(t.draw(renderer, ro, k, style));
        if (o.labels.empty())
          labels.push_back(fmt::format("strain {:.0f}", t.reader.read_frame(k).strain));
      }
    } catch (const std::invalid_argument& e) {
      fmt::print(stderr, "flocsim sheet: {}\n", e.what());
      return kExitBadInput;
    }
  } else {
    if (!o.labels.empty() && o.labels.size() != o.files.size()) {
      fmt::print(stderr, "flocsim sheet: {} labels for {} files\n", o.labels.size(), o.files.size());
      return kExitBadInput;
    }
    render::Renderer renderer(o.threads);
    for (const std::string& file : o.files) {
      const DrawableTrajectory t(file, o.color == "floc", o.g_window);
      panels.push_back(t.draw(renderer, ro, t.reader.frames() - 1, style));
      if (o.labels.empty()) labels.push_back(t.scene.name);
    }
  }
  render::write_png(o.out, render::contact_sheet(panels, labels, o.columns));
  fmt::print("flocsim sheet: {} panels in {}\n", panels.size(), o.out);
  return kExitOk;
}

int render_snapshots(const std::string& file, const std::string& frames, const std::string& out_dir,
                     int width, int height, const std::string& view, const std::string& color) {
  const auto written =
      render_frames(file, frames, out_dir, width, height, view, color, false, 1, 1);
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
