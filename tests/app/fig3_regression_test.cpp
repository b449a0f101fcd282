// Physics regression: short versions of the shipped Fig. 3(a) and 3(c) scenes (seed 1, strain 4)
// run through `flocsim run` and `flocsim analyze` must give the metrics pinned in
// tests/data/regression/<scene>_short.expected.toml. A change anywhere in the physics (drag,
// joints, bending, contacts, friction, the integrator) moves these numbers.
//
// Same seed, same build: a run is bit-identical on any thread count (README.md), so the pinned
// values are reproduced exactly by the Debian 12 / GCC 12 build that CI uses. The tolerance,
// 1e-9 relative, leaves room only for a harmless reordering of a sum in the metrics, not for a
// change of the dynamics: round-off differences in the dynamics grow by many orders of
// magnitude over strain 4 of a dense suspension. After an intended change of the physics,
// regenerate the files with
//     FLOCSIM_WRITE_EXPECTED=1 ./build/tests/fig3_regression_test
// and say in the commit why the numbers moved.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "analysis/trajectory_analysis.h"

namespace flocsim {
namespace {

namespace fs = std::filesystem;

constexpr double kStrain = 4.0, kFrom = 2.0, kFrameEvery = 0.5;

struct ShortRun {
  TrajectoryAnalysis analysis;
  double n_c_last = 0.0;  // <n_c> of the last frame
};

ShortRun run_short(const std::string& scene) {
  const fs::path dir = fs::path(FLOCSIM_BINARY_DIR) / "fig3_regression";
  fs::create_directories(dir);
  const fs::path out = dir / (scene + ".h5");
  fs::remove(out);
  const std::string command = fmt::format(
      "'{}/flocsim' run '{}/scenes/{}.toml' -o '{}' -q --set run.strain={} "
      "--set run.frame_every={} --set run.checkpoint_every={} --set analysis.from_strain={} "
      "--set render.snapshots=none --threads 1 > '{}' 2>&1",
      FLOCSIM_BINARY_DIR, FLOCSIM_SOURCE_DIR, scene, out.string(), kStrain, kFrameEvery, kStrain,
      kFrom, (dir / (scene + ".log")).string());
  const int status = std::system(command.c_str());
  EXPECT_EQ(status, 0) << command;
  const TrajectoryReader reader = TrajectoryReader::open(out.string());
  ShortRun r;
  r.analysis = analyze_trajectory(reader, AnalysisOptions{kFrom, 0.02, 3.0});
  r.n_c_last = reader.read_observable("contacts_per_fiber").values.back();
  return r;
}

std::string toml_list(const auto& values) {
  std::string s = "[";
  for (std::size_t k = 0; k < values.size(); ++k)
    s += fmt::format("{}{:.17g}", k ? ", " : "", static_cast<double>(values[k]));
  return s + "]";
}

void write_expected(const std::string& scene, const ShortRun& r, const fs::path& file) {
  const TrajectoryAnalysis& a = r.analysis;
  std::ofstream out(file);
  out << fmt::format(
      "# Metrics of scenes/{}.toml, seed 1, run to strain {} (frames every {}, window {}..{}),\n"
      "# written by tests/app/fig3_regression_test.cpp with FLOCSIM_WRITE_EXPECTED=1.\n",
      scene, kStrain, kFrameEvery, kFrom, kStrain);
  out << fmt::format("g_001L = {:.17g}\nn_c = {:.17g}\nn_c_last = {:.17g}\neta_sp = {:.17g}\n",
                     a.g_001L, a.n_c, r.n_c_last, a.eta_sp.value_or(0.0));
  out << fmt::format("frames = {}\nflocs = {}\n", a.frames, toml_list(a.floc_sizes));
  std::vector<double> pp(a.pp.data(), a.pp.data() + 9);
  out << "pp = " << toml_list(pp) << "\ng = " << toml_list(a.g.g) << "\n";
}

void check_scene(const std::string& scene) {
  const ShortRun r = run_short(scene);
  const TrajectoryAnalysis& a = r.analysis;
  const fs::path file =
      fs::path(FLOCSIM_TEST_DATA_DIR) / "regression" / (scene + "_short.expected.toml");
  if (std::getenv("FLOCSIM_WRITE_EXPECTED")) {
    write_expected(scene, r, file);
    GTEST_SKIP() << "wrote " << file;
  }
  const auto expected = toml::parse_file(file.string());
  auto near = [](double actual, double pinned, const char* what) {
    EXPECT_NEAR(actual, pinned, 1e-9 * (1.0 + std::abs(pinned))) << what;
  };
  near(a.g_001L, expected["g_001L"].value<double>().value(), "g(0.01L)");
  near(a.n_c, expected["n_c"].value<double>().value(), "<n_c> over the window");
  near(r.n_c_last, expected["n_c_last"].value<double>().value(), "<n_c> of the last frame");
  near(a.eta_sp.value_or(0.0), expected["eta_sp"].value<double>().value(), "eta_sp");
  EXPECT_EQ(a.frames, expected["frames"].value<int>().value());
  const auto* pp = expected["pp"].as_array();
  ASSERT_EQ(pp->size(), 9u);
  for (int k = 0; k < 9; ++k) near(a.pp(k / 3, k % 3), (*pp)[k].value<double>().value(), "<pp>");
  const auto* g = expected["g"].as_array();
  ASSERT_EQ(g->size(), a.g.g.size());
  for (std::size_t k = 0; k < a.g.g.size(); ++k)
    near(a.g.g[k], (*g)[k].value<double>().value(), "g(r)");
  const auto* flocs = expected["flocs"].as_array();
  ASSERT_EQ(flocs->size(), a.floc_sizes.size());
  for (std::size_t k = 0; k < a.floc_sizes.size(); ++k)
    EXPECT_EQ(a.floc_sizes[k], (*flocs)[k].value<int>().value()) << "floc " << k;
}

TEST(Fig3Regression, ShortFig3aGivesPinnedMetrics) { check_scene("fig3a"); }
TEST(Fig3Regression, ShortFig3cGivesPinnedMetrics) { check_scene("fig3c"); }

}  // namespace
}  // namespace flocsim
