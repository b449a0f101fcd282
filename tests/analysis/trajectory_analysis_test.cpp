// Metric regression: the metrics of a stored trajectory (tests/data/metrics/small_run.h5) equal
// the values pinned when it was made, and the analysis of a hand-built trajectory has the
// known answers.
#include "analysis/trajectory_analysis.h"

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

// A run's analysis with one first bin (pairs, ideal over `frames` frames) and its means.
TrajectoryAnalysis run_with(std::int64_t pairs, double ideal, int frames, double n_c, double eta,
                            std::int64_t close, double kept) {
  TrajectoryAnalysis a;
  a.g.fiber_length = 150.0;
  a.g.bin_width = 3.0;
  a.g.frames = frames;
  a.g.r_over_L = {0.01};
  a.g.pairs = {pairs};
  a.g.ideal_pairs = {ideal};
  a.g.g = {static_cast<double>(pairs) / ideal};
  a.g.g_error = {0.0};
  a.g_001L = a.g.g[0];
  a.frames = frames;
  a.n_c = n_c;
  a.n_c_plateau.steady = true;
  a.eta_sp = eta;
  a.close_pairs = close;
  a.close_pairs_kept = kept;
  return a;
}

TEST(PooledAnalysis, TwoFrozenRealisationsPoolTheirCountsAndSayTheVerdictIsUncertain) {
  // The Fig. 3(a) situation: a frozen floc with no first-bin pair (g = 0) and one with a pair in
  // each of its 100 frames against an ideal 0.053 a frame (g = 18.9). Pooled: 100 / 10.6 = 9.4,
  // flocculated, with a standard error of |g_1 - g_2| / 2 = 9.4 that reaches below 3.
  using Params = std::map<std::string, AttributeValue>;
  const Params one{{"seed", std::int64_t{1}}, {"mu_stat", 20.0}, {"joint", std::string("ball")}};
  Params two = one;
  two["seed"] = std::int64_t{2};
  const PooledAnalysis p = pool_analyses(
      {"s1.h5", "s2.h5"}, {one, two},
      {run_with(0, 5.3, 100, 6.0, 1.0, 40, 0.5), run_with(100, 5.3, 100, 8.0, 3.0, 10, 1.0)});
  EXPECT_EQ(p.g.pairs[0], 100);
  EXPECT_NEAR(p.g_001L, 100.0 / 10.6, 1e-12);
  EXPECT_NEAR(p.g_001L_error, 0.5 * 100.0 / 5.3, 1e-12);
  EXPECT_TRUE(p.flocculated);
  EXPECT_NEAR(p.n_c, 7.0, 1e-12);
  EXPECT_NEAR(p.eta_sp.value(), 2.0, 1e-12);
  EXPECT_EQ(p.close_pairs, 50);
  EXPECT_NEAR(p.close_pairs_kept, (20.0 + 10.0) / 50.0, 1e-12);
  EXPECT_EQ(p.seeds, (std::vector<std::int64_t>{1, 2}));
  const std::string text = summary_text(p);
  EXPECT_NE(text.find("FLOCCULATED"), std::string::npos) << text;
  EXPECT_NE(text.find("per run 0.00, 18.87"), std::string::npos) << text;
  EXPECT_NE(text.find("within one standard error"), std::string::npos) << text;
  const std::string json = to_json(p);
  EXPECT_NE(json.find("\"realisations\": 2, \"files\": [\"s1.h5\", \"s2.h5\"], \"seeds\": [1, 2]"),
            std::string::npos) << json;
  EXPECT_NE(json.find("\"g_001L_pairs\": 100,"), std::string::npos) << json;

  // Two runs with the same first bin: no spread, no uncertainty note.
  const PooledAnalysis same = pool_analyses(
      {"s1.h5", "s2.h5"}, {one, two},
      {run_with(50, 5.0, 100, 6.0, 1.0, 0, 0.0), run_with(50, 5.0, 100, 6.0, 1.0, 0, 0.0)});
  EXPECT_NEAR(same.g_001L, 10.0, 1e-12);
  EXPECT_EQ(same.g_001L_error, 0.0);
  EXPECT_EQ(summary_text(same).find("within one standard error"), std::string::npos);
}

TEST(PooledAnalysis, RefusesRunsOfDifferentSuspensionsAndOneSeedTwice) {
  using Params = std::map<std::string, AttributeValue>;
  const Params one{{"seed", std::int64_t{1}}, {"mu_stat", 20.0}};
  Params no_friction = one;
  no_friction["seed"] = std::int64_t{2};
  no_friction["mu_stat"] = 0.0;
  const auto run = run_with(1, 1.0, 10, 1.0, 1.0, 0, 0.0);
  try {
    pool_analyses({"a.h5", "c.h5"}, {one, no_friction}, {run, run});
    ADD_FAILURE() << "pooled runs of different mu_stat";
  } catch (const TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("mu_stat is 20 there and 0 here"), std::string::npos)
        << e.what();
  }
  try {
    pool_analyses({"a.h5", "copy.h5"}, {one, one}, {run, run});
    ADD_FAILURE() << "pooled one seed twice";
  } catch (const TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("both have seed 1"), std::string::npos) << e.what();
  }
  Params extra = one;
  extra["seed"] = std::int64_t{3};
  extra["attraction"] = 9.0;
  EXPECT_THROW(pool_analyses({"a.h5", "b.h5"}, {one, extra}, {run, run}), TrajectoryError);
}

}  // namespace
}  // namespace flocsim
