// Metric regression: the metrics of a stored trajectory (tests/data/metrics/small_run.h5) equal
// the values pinned when it was made, and the analysis of a hand-built trajectory has the
// known answers.
#include "io/trajectory_analysis.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "model/fiber_geometry.h"

namespace flocsim {
namespace {

const std::string kData = std::string(FLOCSIM_TEST_DATA_DIR) + "/metrics/";

TEST(MetricRegression, StoredTrajectoryGivesPinnedMetrics) {
  // Same binary arithmetic on the same frames: agreement to 1e-12 relative allows only for a
  // different summation order in a future refactoring, not for a change of definition.
  const auto expected = toml::parse_file(kData + "small_run.expected.toml");
  const std::string copy = std::string(FLOCSIM_BINARY_DIR) + "/small_run_copy.h5";
  std::filesystem::copy_file(kData + "small_run.h5", copy,
                             std::filesystem::copy_options::overwrite_existing);
  const TrajectoryAnalysis a =
      analyze_trajectory(TrajectoryReader::open(copy), AnalysisOptions{0.5, 0.02, 3.0});
  auto near = [](double actual, double pinned) {
    EXPECT_NEAR(actual, pinned, 1e-12 * (1.0 + std::abs(pinned)));
  };
  near(a.g_001L, expected["g_001L"].value<double>().value());
  near(a.n_c, expected["n_c"].value<double>().value());
  near(a.eta_sp.value(), expected["eta_sp"].value<double>().value());
  near(a.from_strain, expected["from_strain"].value<double>().value());
  EXPECT_EQ(a.frames, expected["frames"].value<int>().value());
  const auto* pp = expected["pp"].as_array();
  ASSERT_EQ(pp->size(), 9u);
  for (int k = 0; k < 9; ++k) near(a.pp(k / 3, k % 3), (*pp)[k].value<double>().value());
  const auto* g = expected["g"].as_array();
  ASSERT_EQ(g->size(), a.g.g.size());
  for (std::size_t k = 0; k < a.g.g.size(); ++k) near(a.g.g[k], (*g)[k].value<double>().value());
  const auto* flocs = expected["flocs"].as_array();
  ASSERT_EQ(flocs->size(), a.floc_sizes.size());
  for (std::size_t k = 0; k < a.floc_sizes.size(); ++k)
    EXPECT_EQ(a.floc_sizes[k], (*flocs)[k].value<int>().value());
}

TEST(TrajectoryAnalysis, PlantedFlocIsFlocculatedAndAlignedFibersGiveXX) {
  // Two frames of 40 straight rigid fibers along x: 20 centres packed within 0.004 L of one
  // point, 20 spread on a lattice. g(0.01L) counts the packed pairs: far above 3. <pp> = xx.
  ModelSpec spec;
  spec.segments = 1;
  spec.fibers = 40;
  spec.box = 2.0;
  const Params P = make_params(spec);
  const std::string path = std::string(FLOCSIM_BINARY_DIR) + "/planted.h5";
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, P, "name = \"planted\"\n");
    State s;
    s.segments_per_fiber = 1;
    const Quat along_x = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX());
    const double side = P.box_side;
    for (int f = 0; f < 40; ++f) {
      const Vec3 c = f < 20 ? Vec3(side / 2, side / 2, side / 2) +
                                  0.004 * P.L * Vec3(std::cos(f), std::sin(f), 0.1 * (f % 5))
                            : Vec3((f % 4 + 0.5) * side / 4, ((f / 4) % 5 + 0.5) * side / 5, 0.1 * side);
      s.r.push_back(c);
      s.q.push_back(along_x);
    }
    for (int frame = 0; frame < 2; ++frame) {
      s.step = frame;
      s.strain = frame;
      FrameObservables obs;
      obs.contacts_per_fiber = 2.0;
      w.append_frame(s, LeesEdwardsBox::at_strain(side, s.strain), obs);
    }
    w.write_checkpoint(s);
  }
  const TrajectoryAnalysis a = analyze_trajectory(TrajectoryReader::open(path), AnalysisOptions{0.0, 0.02, 3.0});
  EXPECT_GT(a.g_001L, 100.0);
  EXPECT_TRUE(a.flocculated);
  // The first bin's counts: all 190 pairs of the packed 20 in each of the 2 frames, against an
  // ideal gas's 2 * (40 * 39 / 2) * V_0 / V; with N fixed, g(0.01L) is their ratio.
  const double V_0 = 4.0 / 3.0 * std::numbers::pi * std::pow(0.02 * P.L, 3);
  EXPECT_EQ(a.g.pairs.front(), 380);
  EXPECT_NEAR(a.g.ideal_pairs.front(), 2.0 * 780.0 * V_0 / std::pow(P.box_side, 3), 1e-12);
  EXPECT_NEAR(a.g_001L, 380.0 / a.g.ideal_pairs.front(), 1e-9 * a.g_001L);
  EXPECT_NE(to_json(a).find("\"g_001L_pairs\": 380,"), std::string::npos);
  EXPECT_NE(summary_text(a).find("from 380 centre pairs in the first bin"), std::string::npos);
  // The two frames are the same arrangement: the packed 20's 190 pairs are the only ones within
  // 0.1 L (the lattice is 0.4 L apart), all kept, and the summary says g(r) is one arrangement.
  EXPECT_EQ(a.close_pairs, 190);
  EXPECT_EQ(a.close_pairs_kept, 1.0);
  EXPECT_NE(to_json(a).find("\"close_pairs\": 190, \"close_pairs_kept\": 1,"), std::string::npos);
  const std::string summary = summary_text(a);
  EXPECT_NE(summary.find("100% of the 190 centre pairs within 0.1 L"), std::string::npos) << summary;
  EXPECT_NE(summary.find("most close pairs last the window"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("held by its images"), std::string::npos) << "no floc data: no spanning";
  EXPECT_NEAR(a.pp(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(a.pp.trace(), 1.0, 1e-12);
  EXPECT_NEAR(a.n_c, 2.0, 1e-12);
  EXPECT_EQ(a.frames, 2);
}

}  // namespace
}  // namespace flocsim
