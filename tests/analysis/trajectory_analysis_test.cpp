// Metric regression: the metrics of a stored trajectory (tests/data/metrics/small_run.h5) equal
// the values pinned when it was made, and the analysis of a hand-built trajectory has the
// known answers.
#include "analysis/trajectory_analysis.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "frozen_trajectory.h"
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

using test::analyse_frozen;

TEST(TrajectoryAnalysis, CrossedFibersGiveContactsBothWaysFlocSizesAndTheFlocSeries) {
  // Six straight 3-segment fibers, frozen over 4 frames. 0 (along x) is crossed at the middle of
  // its middle segment by 1 (along y, just above it), and 1 likewise by 2 (along x, above 1):
  // one segment pair each. 5 (along y) crosses 4 (along x) over 4's joint between segments 0 and
  // 1: the two end caps there are both within range, so that fiber pair touches at two segment
  // pairs. 3 is alone. So 4 segment-pair contacts and 3 fiber pairs among 6 fibers:
  // <n_c> = 2 * 4 / 6 by segment pairs, 2 * 3 / 6 by distinct fibers; flocs {0, 1, 2}, {4, 5}.
  ModelSpec spec;
  spec.segments = 3;
  spec.fibers = 6;
  spec.box = 3.0;
  const Params P = make_params(spec);
  const double l = P.l, side = P.box_side, rise = 2.0 + 0.5 * P.h_c;  // axis to axis [b]
  const Quat along_x = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX());
  const Quat along_y = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY());
  State s;
  s.segments_per_fiber = 3;
  auto fiber = [&](const Vec3& centre, const Quat& q) {
    for (int k = 0; k < 3; ++k) {
      s.r.push_back(centre + 2.0 * l * (k - 1) * (q * Vec3::UnitZ()));
      s.q.push_back(q);
    }
  };
  const Vec3 a(0.3 * side, 0.3 * side, 0.3 * side), b(0.7 * side, 0.7 * side, 0.5 * side);
  fiber(a, along_x);
  fiber(a + Vec3(0, 0, rise), along_y);
  fiber(a + Vec3(0, 0, 2 * rise), along_x);
  fiber(Vec3(0.7 * side, 0.2 * side, 0.8 * side), along_x);
  fiber(b, along_x);
  fiber(b + Vec3(-l, 0, rise), along_y);  // over the joint of 4's segments 0 and 1
  // The analysis finds contacts with the segments of the stored scene: 3 per fiber.
  const TrajectoryAnalysis a_ = analyse_frozen(
      "crossed", P, "name = \"crossed\"\n[fiber]\nsegments = 3\n[suspension]\nbox = 3\n", s, 4);
  EXPECT_NEAR(a_.n_c_segment_pairs.mean, 8.0 / 6.0, 1e-12);
  EXPECT_NEAR(a_.n_c_fibers.mean, 1.0, 1e-12);
  EXPECT_NEAR(a_.n_c_fibers.error, 0.0, 1e-12);  // every frame the same
  ASSERT_EQ(a_.floc_size_distribution.size(), 2u);
  EXPECT_EQ(a_.floc_size_distribution[0].size, 2);
  EXPECT_EQ(a_.floc_size_distribution[1].size, 3);
  for (const FlocSizeCount& c : a_.floc_size_distribution) {
    EXPECT_NEAR(c.flocs_per_frame, 1.0, 1e-12);
    EXPECT_NEAR(c.fiber_share, c.size / 6.0, 1e-12);
  }
  ASSERT_EQ(a_.floc_series.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a_.floc_series[k].strain, k);
    EXPECT_EQ(a_.floc_series[k].flocs, 2);
    EXPECT_EQ(a_.floc_series[k].largest, 3);
    EXPECT_EQ(a_.floc_series[k].large_flocs, 2);  // 2 and 3 fibers are both >= 10 % of 6
    EXPECT_FALSE(a_.floc_series[k].largest_spans);
    EXPECT_NEAR(a_.floc_series[k].n_c_segment_pairs, 8.0 / 6.0, 1e-12);
  }
  // g over 0.02-0.2 L against a brute force over the 15 centre pairs (the centres lie far from
  // every face, so the plain distance is the minimum image): pairs in the band over the ideal
  // gas's 15 * V_band / V.
  std::vector<Vec3> centres;
  for (int f = 0; f < 6; ++f) centres.push_back(s.r[3 * f + 1]);
  int in_band = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      const double d = (centres[i] - centres[j]).norm() / P.L;
      in_band += d >= 0.02 && d < 0.2 ? 1 : 0;
    }
  EXPECT_EQ(in_band, 2);  // 0-2 (2 rise, 0.029 L) and 4-5 (0.17 L); 0-1 and 1-2 lie within 0.02 L
  const double band_volume = 4.0 / 3.0 * std::numbers::pi * (std::pow(0.2 * P.L, 3) - std::pow(0.02 * P.L, 3));
  EXPECT_NEAR(a_.g_band.mean, in_band / (15.0 * band_volume / std::pow(side, 3)), 1e-9);
  const std::string json = to_json(a_);
  EXPECT_NE(json.find("\"n_c_fibers\": {\"mean\": 1, \"error\": 0}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"floc_size_distribution\": [[2, 1, "), std::string::npos) << json;
  EXPECT_NE(json.find("\"floc_series\": [[0, 2, 2, 3, 0, 1, 1.3333333333333333, "), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"fibers\": 6, \"box\": 3, "), std::string::npos) << json;
  EXPECT_NE(json.find("{\"mode\": \"gradient\", \"k_side\": 1, \"S\": "), std::string::npos) << json;
  const std::string summary = summary_text(a_);
  EXPECT_NE(summary.find("1.000 +- 0.000 other fibers touched per fiber; 1.333 +- 0.000 segment pairs"),
            std::string::npos) << summary;
  EXPECT_NE(summary.find("2.0 flocs per frame holding 83% of the fibers"), std::string::npos) << summary;
  const AnalysisRecord record = to_record(a_);
  EXPECT_EQ(record.datasets.at("floc_series").shape, (std::vector<std::size_t>{4, 8}));
}

TEST(TrajectoryAnalysis, ElasticEnergyOfABentFiberIsHalfKappaAlphaSquared) {
  // Two inherently straight 3-segment fibers (theta_eq = phi_eq = 0), far apart: one straight,
  // one with its last segment turned by alpha about x at the joint. Only that joint stores
  // energy, kappa_b alpha^2 / 2 (Eq. 3 for a small or large pure bend: psi = alpha e1), so the
  // energy per fiber is kappa_b alpha^2 / 4, in every frame.
  ModelSpec spec;
  spec.segments = 3;
  spec.fibers = 2;
  spec.box = 3.0;
  spec.theta_eq = spec.phi_eq = 0.0;
  const Params P = make_params(spec);
  const double l = P.l, side = P.box_side, alpha = 0.3;
  State s;
  s.segments_per_fiber = 3;
  const Vec3 c(0.3 * side, 0.3 * side, 0.3 * side);
  for (int k = 0; k < 3; ++k) {  // straight, along z
    s.r.push_back(c + Vec3(0.0, 0.0, 2.0 * l * (k - 1)));
    s.q.push_back(Quat::Identity());
  }
  const Vec3 d(0.7 * side, 0.7 * side, 0.4 * side);
  s.r.push_back(d);
  s.q.push_back(Quat::Identity());
  s.r.push_back(d + Vec3(0.0, 0.0, 2.0 * l));
  s.q.push_back(Quat::Identity());
  const Quat bent(Eigen::AngleAxisd(alpha, Vec3::UnitX()));
  s.r.push_back(d + Vec3(0.0, 0.0, 3.0 * l) + l * (bent * Vec3::UnitZ()));  // from the joint
  s.q.push_back(bent);
  const TrajectoryAnalysis a = analyse_frozen(
      "bent", P,
      "name = \"bent\"\n[fiber]\nsegments = 3\ntheta_eq = 0\nphi_eq = 0\n[suspension]\nbox = 3\n", s, 3);
  const double expected = P.kappa_b * alpha * alpha / 4.0;
  EXPECT_NEAR(a.elastic_energy.mean, expected, 1e-9 * expected);
  ASSERT_EQ(a.floc_series.size(), 3u);
  EXPECT_NEAR(a.floc_series[2].elastic_energy, expected, 1e-9 * expected);
  EXPECT_NE(summary_text(a).find("per fiber stored in the joints"), std::string::npos);
}

TEST(BatchMean, BlocksOfCorrelatedFramesGiveTheSpreadOfTheirMeans) {
  // 20 frames in 10 blocks of 2: block means 0, 1, 0, 1, ... (each block two equal frames), so
  // the mean is 0.5 and the error sqrt(var(block means) / 10) = sqrt(0.2778 / 10); frames taken
  // as independent would say sqrt(0.263 / 20), too small by the correlation.
  std::vector<double> frames;
  for (int b = 0; b < 10; ++b) frames.insert(frames.end(), 2, b % 2);
  const WindowMean m = batch_mean(frames);
  EXPECT_DOUBLE_EQ(m.mean, 0.5);
  EXPECT_NEAR(m.error, std::sqrt(10.0 * 0.25 / 9.0 / 10.0), 1e-15);
  EXPECT_TRUE(std::isnan(batch_mean(std::vector<double>{}).mean));
  const WindowMean one = batch_mean(std::vector<double>{2.0});
  EXPECT_EQ(one.mean, 2.0);
  EXPECT_TRUE(std::isnan(one.error));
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

TEST(LargestFlocHalvedAt, TheFirstFrameWithHalfTheFibersOrFewer) {
  const auto series = [](std::vector<std::pair<double, int>> largest) {
    std::vector<FlocFrame> out;
    for (const auto& [strain, n] : largest) out.push_back({strain, n > 0 ? 1 : 0, 0, n});
    return out;
  };
  // 10 fibers: 6 is more than half, 5 is half (lost half its fibers), 7 later does not undo it.
  EXPECT_EQ(largest_floc_halved_at(series({{0, 10}, {1, 6}, {2, 5}, {3, 7}})), 2.0);
  EXPECT_EQ(largest_floc_halved_at(series({{0, 10}, {1, 9}, {2, 6}})), std::nullopt);
  // Without a floc at the start there is nothing to lose.
  EXPECT_EQ(largest_floc_halved_at(series({{0, 0}, {1, 0}})), std::nullopt);
  EXPECT_EQ(largest_floc_halved_at({}), std::nullopt);
}

}  // namespace
}  // namespace flocsim
