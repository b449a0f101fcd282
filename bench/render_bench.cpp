// Renderer throughput (DESIGN §8): frames per second for 1000 fibers x 5 segments at 1024x1024,
// 4x MSAA, on llvmpipe. Mesa reads its thread count once per process, so each run measures one
// count: render_bench --render_threads=N (default 1); see bench/README.md. --write_png=DIR writes
// one picture per case instead of timing (to compare two builds' pictures pixel by pixel).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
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

}  // namespace

int main(int argc, char** argv) {
  // --render_threads=N is ours; the rest goes to Google Benchmark.
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--render_threads=", 17) == 0)
      render_threads = std::atoi(argv[i] + 17);
    else if (std::strncmp(argv[i], "--write_png=", 12) == 0)
      write_png_dir = argv[i] + 12;
    else
      rest.push_back(argv[i]);
  }
  int rest_count = int(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
