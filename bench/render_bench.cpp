// Renderer throughput (DESIGN §8): frames per second for 1000 fibers x 5 segments at 1024x1024,
// 4x MSAA, on llvmpipe. Mesa reads its thread count once per process, so each run measures one
// count: render_bench --render_threads=N (default 1); see bench/README.md. --write_png=DIR writes
// one picture per case instead of timing (to compare two builds' pictures pixel by pixel).
// --side_by_side=P times P processes drawing the iso 4x MSAA frame at once, each with its own
// renderer (as `flocsim render --processes P` draws a sequence), --frames_each=F frames each.
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "render/png.h"
#include "render/renderer.h"

namespace {

using flocsim::render::Frame;
using flocsim::render::Renderer;
using flocsim::render::RenderOptions;
using flocsim::render::View;

int render_threads = 1;
int side_by_side = 0;   // > 0: processes drawing at once, instead of Google Benchmark
int frames_each = 40;
std::string write_png_dir;  // non-empty: write the pictures there and time nothing

// Straight fibers of length L = 150 b (5 segments, l = 15, b = 1) with uniform random centres in
// a cube of side 1.5 L and uniform random orientations, from a fixed seed.
Frame random_fibers(int fibers) {
  constexpr int segments = 5;
  constexpr double l = 15.0, side = 1.5 * 2.0 * l * segments;
  Frame frame;
  frame.box_edges = Eigen::Vector3d::Constant(side);
  frame.segment_half_length = l;
  frame.le_offset = 0.25 * side;
  std::mt19937_64 rng(20040501);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal;
  for (int f = 0; f < fibers; ++f) {
    const Eigen::Vector3d centre(side * uniform(rng), side * uniform(rng), side * uniform(rng));
    // A normalised Gaussian 4-vector is a uniform random rotation.
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d p = q * Eigen::Vector3d::UnitZ();
    for (int s = 0; s < segments; ++s) {
      frame.position.push_back(centre + (2.0 * l * (s - 0.5 * (segments - 1))) * p);
      frame.orientation.push_back(q);
      frame.fiber_index.push_back(f);
    }
  }
  return frame;
}

void BM_RenderFrame(benchmark::State& state) {
  static Renderer renderer(render_threads);
  const Frame frame = random_fibers(1000);
  RenderOptions options;
  options.width = options.height = 1024;
  options.view = static_cast<View>(state.range(0));
  options.samples = int(state.range(1));
  options.periodic_images = state.range(2) != 0;
  if (!write_png_dir.empty()) {
    flocsim::render::write_png(write_png_dir + "/view" + std::to_string(state.range(0)) +
                                   "_samples" + std::to_string(state.range(1)) + "_images" +
                                   std::to_string(state.range(2)) + ".png",
                               renderer.render(frame, options));
    for (auto _ : state) {
    }
    return;
  }
  benchmark::DoNotOptimize(renderer.render(frame, options));  // warm-up: shader compilation
  // Process CPU time covers llvmpipe's rasteriser threads too, which the "CPU" column (this
  // thread only) misses; on a shared machine it is the steadier figure.
  const std::clock_t cpu_start = std::clock();
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(frame, options));
  const double cpu_seconds = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["process_cpu_ms"] = 1e3 * cpu_seconds / double(state.iterations());
  state.counters["threads"] = render_threads;
}
// Args: view (0 iso, 1 flow–gradient, 2 flow–vorticity), MSAA samples, periodic images.
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"view", "samples", "images"})
    ->Args({0, 4, 0})
    ->Args({0, 1, 0})
    ->Args({1, 4, 0})
    ->Args({0, 4, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

RenderOptions iso_msaa_options() {
  RenderOptions options;
  options.width = options.height = 1024;
  options.view = View::iso;
  options.samples = 4;
  return options;
}

// `processes` processes, forked before any OpenGL context exists, each warm (shaders compiled)
// before a common start, then drawing `frames_each` frames: frames per second in all over the
// wall time from the start to the last one's end, and CPU ms per frame of all of them.
int run_side_by_side(int processes) {
  int ready[2], go[2], cpu_times[2];
  if (pipe(ready) != 0 || pipe(go) != 0 || pipe(cpu_times) != 0) return 1;
  std::vector<pid_t> pids;
  for (int p = 0; p < processes; ++p) {
    const pid_t pid = fork();
    if (pid < 0) return 1;
    if (pid == 0) {
      Renderer renderer(render_threads);
      const Frame frame = random_fibers(1000);
      const RenderOptions options = iso_msaa_options();
      benchmark::DoNotOptimize(renderer.render(frame, options));
      char byte = 1;
      if (write(ready[1], &byte, 1) != 1 || read(go[0], &byte, 1) != 1) _exit(1);
      const std::clock_t cpu_start = std::clock();  // this process's threads, llvmpipe's too
      for (int f = 0; f < frames_each; ++f) benchmark::DoNotOptimize(renderer.render(frame, options));
      const double cpu = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
      _exit(write(cpu_times[1], &cpu, sizeof cpu) == sizeof cpu ? 0 : 1);
    }
    pids.push_back(pid);
  }
  close(ready[1]);  // so that a read sees the end once every child has gone
  close(cpu_times[1]);
  char byte = 0;
  for (int p = 0; p < processes; ++p)
    if (read(ready[0], &byte, 1) != 1) return 1;
  const auto start = std::chrono::steady_clock::now();
  const std::vector<char> bytes(std::size_t(processes), 1);
  if (write(go[1], bytes.data(), bytes.size()) != ssize_t(bytes.size())) return 1;
  int failed = 0;
  for (const pid_t pid : pids) {
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double cpu = 0.0;
  for (int p = 0; p < processes - failed; ++p) {
    double c = 0.0;
    if (read(cpu_times[0], &c, sizeof c) != sizeof c) return 1;
    cpu += c;
  }
  const double frames = double(processes) * frames_each;
  std::printf("side by side: %d processes x %d frames, %d llvmpipe thread%s each: %.2f frames/s in "
              "all (%.1f ms of wall per frame), %.1f CPU ms per frame\n",
              processes, frames_each, render_threads, render_threads == 1 ? "" : "s",
              frames / wall, 1e3 * wall / frames, 1e3 * cpu / frames);
  return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  // --render_threads=N is ours; the rest goes to Google Benchmark.
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--render_threads=", 17) == 0)
      render_threads = std::atoi(argv[i] + 17);
    else if (std::strncmp(argv[i], "--write_png=", 12) == 0)
      write_png_dir = argv[i] + 12;
    else if (std::strncmp(argv[i], "--side_by_side=", 15) == 0)
      side_by_side = std::atoi(argv[i] + 15);
    else if (std::strncmp(argv[i], "--frames_each=", 14) == 0)
      frames_each = std::atoi(argv[i] + 14);
    else
      rest.push_back(argv[i]);
  }
  if (side_by_side > 0) return run_side_by_side(side_by_side);
  int rest_count = int(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
