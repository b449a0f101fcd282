// Neighbour search cost per step: CellList::build + find_pairs at the density of the paper's
// Fig. 3 system (160 fibers of 5 segments, r_p = 75, l = 15 b, in a cube of side 1.5 L = 225 b:
// 800 segments), cutoff 2l + 2b + h_c = 32.33 b, sheared box (offset 0.3 side). Larger systems
// keep the density, so the cost per segment should stay flat (linear scaling).
//
//   cmake --build build --target cell_list_bench && ./build/bench/cell_list_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "dynamics/cell_list.h"

namespace {

using flocsim::CellList;
using flocsim::LeesEdwardsBox;
using flocsim::NeighbourPair;
using flocsim::Vec3;

constexpr double kHalfLength = 15.0;  // l [b]
constexpr int kSegmentsPerFiber = 5;
constexpr double kPaperSide = 225.0;  // [b], holding 800 segments
constexpr double kPaperSegments = 800.0;
constexpr double kCutoff = 2.0 * kHalfLength + 2.0 + 0.33;  // [b]

// Straight fibers, centre of mass uniform in the box, orientation uniform.
std::vector<Vec3> random_fibers(int segments, double side) {
  std::mt19937_64 rng(2004);
  std::uniform_real_distribution<double> in_box(0.0, side);
  std::normal_distribution<double> normal;
  std::vector<Vec3> centres;
  for (int f = 0; f < segments / kSegmentsPerFiber; ++f) {
    const Vec3 com(in_box(rng), in_box(rng), in_box(rng));
    const Vec3 p = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    for (int s = 0; s < kSegmentsPerFiber; ++s) {
      centres.push_back(com + (2.0 * kHalfLength * (s - 0.5 * (kSegmentsPerFiber - 1))) * p);
    }
  }
  return centres;
}

void BM_CellListBuildAndFindPairs(benchmark::State& state) {
  const int segments = static_cast<int>(state.range(0));
  const double side = kPaperSide * std::cbrt(segments / kPaperSegments);  // same density
  const LeesEdwardsBox box{side, 0.3 * side};
  const std::vector<Vec3> centres = random_fibers(segments, side);
  CellList list;
  std::vector<NeighbourPair> pairs;
  for (auto _ : state) {
    list.build(box, centres, kCutoff);
    list.find_pairs(pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.SetComplexityN(segments);
  state.counters["cells_per_side"] = list.cells_per_side();
  state.counters["pairs"] = static_cast<double>(pairs.size());
  // Time per segment: flat when the search is O(N).
  state.counters["per_segment"] = benchmark::Counter(
      static_cast<double>(segments),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CellListBuildAndFindPairs)
    ->Arg(800)
    ->Arg(2000)
    ->Arg(8000)
    ->Arg(80000)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
