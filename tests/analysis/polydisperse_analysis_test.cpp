// Polydisperse runs in files and in the analysis: [classes] in scenes, a trajectory of fibers of
// different lengths read back bit for bit with its per-fiber /parameters, and the per-class
// contacts, floc membership and g of a planted configuration.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include "analysis/trajectory_analysis.h"
#include "dynamics/initial_configuration.h"
#include "frozen_trajectory.h"
#include "io/h5md.h"
#include "io/scene.h"

namespace flocsim {
namespace {

const std::string kBimodal =
    "name = \"bimodal\"\n[classes]\nfraction = [0.25, 0.75]\nsegments = [2, 4]\n"
    "theta_eq = [0.0, 0.3]\n[suspension]\nfibers = 4\nbox = 3\n";

std::string path_of(const std::string& name) {
  return std::string(FLOCSIM_BINARY_DIR) + "/" + name + ".h5";
}

TEST(PolydisperseScene, ClassListsParseRoundTripAndBadOnesNameTheirLine) {
  const Scene s = parse_scene(kBimodal, "cases/bimodal.toml");
  EXPECT_EQ(s.model.class_fraction, (std::vector<double>{0.25, 0.75}));
  EXPECT_EQ(s.model.class_segments, (std::vector<int>{2, 4}));
  EXPECT_TRUE(s.model.class_stiffness.empty());
  const Scene again = parse_scene(format_scene(s), "cases/formatted.toml");
  EXPECT_EQ(again.model.class_fraction, s.model.class_fraction);
  EXPECT_EQ(again.model.class_segments, s.model.class_segments);
  EXPECT_EQ(again.model.class_theta_eq, s.model.class_theta_eq);
  EXPECT_TRUE(again.model.class_phi_eq.empty());
  const auto error_of = [](const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      parse_scene(text, "cases/bad.toml", sets);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A fraction list that does not sum to 1, at its line; a length that is not an integer.
  const std::string sum = error_of("[classes]\nfraction = [0.5, 0.4]\n");
  EXPECT_NE(sum.find("cases/bad.toml:2: classes.fraction = [0.5, 0.4]"), std::string::npos) << sum;
  EXPECT_NE(sum.find("sum to 1 (these sum to 0.9)"), std::string::npos) << sum;
  const std::string segments = error_of(kBimodal, {"classes.segments=[2.5, 4]"});
  EXPECT_NE(segments.find("classes.segments"), std::string::npos) << segments;
  EXPECT_NE(segments.find("a list of integers"), std::string::npos) << segments;
  const std::string negative = error_of(kBimodal, {"classes.segments=[-2, 4]"});
  EXPECT_NE(negative.find("segment counts (fiber lengths) in [1, 1000]"), std::string::npos)
      << negative;
  const std::string star = error_of(kBimodal + "[initial]\nconfiguration = \"star\"\n");
  EXPECT_NE(star.find("five fibers of [fiber]"), std::string::npos) << star;
}

TEST(PolydisperseTrajectory, FramesCheckpointAndPerFiberParametersReadBack) {
  const Scene scene = parse_scene(kBimodal, "cases/bimodal.toml");
  const Params P = make_params(scene.model);
  ASSERT_EQ(P.fiber_lengths(), (std::vector<int>{2, 4, 4, 4}));
  State s = random_suspension(P, 3);
  s.step = 2500;  // strain 0.5 in the default steps of 2e-4
  s.strain = 0.5;
  const std::string path = path_of("polydisperse_trajectory");
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, P, scene.text);
    w.append_frame(s, LeesEdwardsBox::at_strain(P.box_side, s.strain), FrameObservables{});
    w.write_checkpoint(s);
    State uniform;  // a state of another layout is refused
    uniform.segments_per_fiber = 14;
    uniform.r.resize(14);
    uniform.q.resize(14);
    EXPECT_THROW(w.write_checkpoint(uniform), TrajectoryError);
  }
  const TrajectoryReader r = TrajectoryReader::open(path);
  EXPECT_EQ(r.segments_per_fiber(), 0);
  EXPECT_EQ(r.fiber_lengths(), P.fiber_lengths());
  EXPECT_EQ(r.fibers(), 4);
  EXPECT_EQ(r.fiber_index(), (std::vector<std::int32_t>{0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3}));
  const State back = r.read_state(0);
  EXPECT_TRUE(back.same_layout(s));
  for (int i = 0; i < s.segments(); ++i) {
    EXPECT_EQ(back.r[i], s.r[i]);
    EXPECT_EQ(back.q[i].coeffs(), s.q[i].coeffs());
  }
  const auto checkpoint = r.read_checkpoint();
  ASSERT_TRUE(checkpoint);
  EXPECT_TRUE(checkpoint->state.same_layout(s));
  EXPECT_EQ(checkpoint->state.r.back(), s.r.back());

  // /parameters: each fiber's class and values.
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const auto ints = [&](const char* name) {
    std::vector<int> v(4);
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    EXPECT_GE(H5Dread(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
    H5Dclose(d);
    return v;
  };
  const auto doubles = [&](const char* name) {
    std::vector<double> v(4);
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
    H5Dclose(d);
    return v;
  };
  EXPECT_EQ(ints("/parameters/fiber_class"), (std::vector<int>{0, 1, 1, 1}));
  EXPECT_EQ(ints("/parameters/fiber_segments"), (std::vector<int>{2, 4, 4, 4}));
  EXPECT_EQ(doubles("/parameters/fiber_theta_eq"), (std::vector<double>{0.0, 0.3, 0.3, 0.3}));
  const std::vector<double> stiffness = doubles("/parameters/fiber_stiffness");
  EXPECT_DOUBLE_EQ(stiffness[1], P.classes[1].stiffness);
  EXPECT_DOUBLE_EQ(stiffness[0] / stiffness[1], 16.0);  // same E_Y I, half the length
  H5Fclose(file);
  const auto attributes = r.parameters();
  EXPECT_EQ(std::get<std::string>(attributes.at("class_segments")), "[2, 4]");
  EXPECT_EQ(std::get<std::int64_t>(attributes.at("total_segments")), 14);
}

// `fibers` fibers, half of 2 and half of 4 segments, in a box of 3 L.
Scene half_and_half(const std::string& name, int fibers) {
  return parse_scene(fmt::format("name = \"{}\"\n[classes]\nfraction = [0.5, 0.5]\n"
                                 "segments = [2, 4]\n[suspension]\nfibers = {}\nbox = 3\n",
                                 name, fibers),
                     "cases/" + name + ".toml");
}

TEST(PolydisperseAnalysis, PlantedContactsGivePerClassContactsAndFlocMembership) {
  // Classes [2, 4] segments, half each of 4 fibers: short 0, 1 and long 2, 3, straight. Long 2
  // (along x) is crossed at the middle of its segment 1 by long 3 (along y, above it) and at
  // the middle of its segment 2 by short 0 (along y, below it); short 1 is alone. Two segment
  // pairs: contacts per fiber 1, 0 (short) and 2, 1 (long); the floc {0, 2, 3}.
  const Scene scene = half_and_half("planted", 4);
  const Params P = make_params(scene.model);
  const double l = P.l, side = P.box_side, rise = 2.0 + 0.5 * P.h_c;
  const Quat along_x = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX());
  const Quat along_y = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitY());
  State s;
  s.set_fiber_lengths(P.fiber_lengths());
  auto fiber = [&](int n, const Vec3& centre, const Quat& q) {
    for (int k = 0; k < n; ++k) {
      s.r.push_back(centre + 2.0 * l * (k - 0.5 * (n - 1)) * (q * Vec3::UnitZ()));
      s.q.push_back(q);
    }
  };
  const Vec3 a = Vec3::Constant(0.4 * side);
  fiber(2, a + Vec3(l, l, -rise), along_y);  // its segment 0 under 2's segment 2
  fiber(2, Vec3(0.8, 0.2, 0.8) * side, along_x);
  fiber(4, a, along_x);
  fiber(4, a + Vec3(-l, l, rise), along_y);  // its segment 1 over 2's segment 1
  const TrajectoryAnalysis a_ = test::analyse_frozen("polydisperse_planted", P, scene.text, s, 3);
  EXPECT_NEAR(a_.n_c_segment_pairs.mean, 2.0 * 2 / 4, 1e-12);
  ASSERT_EQ(a_.classes.size(), 2u);
  const ClassAnalysis &shorter = a_.classes[0], &longer = a_.classes[1];
  EXPECT_EQ(shorter.segments, 2);
  EXPECT_EQ(longer.fibers, 2);
  EXPECT_NEAR(shorter.n_c.mean, 0.5, 1e-12);
  EXPECT_NEAR(longer.n_c.mean, 1.5, 1e-12);
  EXPECT_NEAR(longer.n_c.error, 0.0, 1e-12);  // the same every frame
  EXPECT_NEAR(shorter.n_c_fibers.mean, 0.5, 1e-12);
  EXPECT_NEAR(shorter.in_flocs.mean, 0.5, 1e-12);
  EXPECT_NEAR(longer.in_flocs.mean, 1.0, 1e-12);
  EXPECT_NEAR(longer.in_largest.mean, 1.0, 1e-12);
  EXPECT_NEAR(shorter.share_of_largest.mean, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(longer.share_of_largest.mean, 2.0 / 3.0, 1e-12);
  // g within a class: the two short fibers lie far apart, no pair in the first bin.
  EXPECT_EQ(shorter.g_001L_pairs, 0);
  EXPECT_DOUBLE_EQ(shorter.g_001L, 0.0);
  const std::string json = to_json(a_);
  EXPECT_NE(json.find("\"classes\": [{\"segments\": 2, \"fibers\": 2, "), std::string::npos) << json;
  const std::string summary = summary_text(a_);
  EXPECT_NE(summary.find("class 1       N_seg 4, 2 fibers"), std::string::npos) << summary;
  EXPECT_EQ(to_record(a_).datasets.at("classes").shape, (std::vector<std::size_t>{2, 17}));
}

TEST(PolydisperseAnalysis, AClassWithoutFibersIsReportedAsSuch) {
  // One fiber in two classes of half each: largest remainders give it to the first class, and
  // the second has none, which the report says instead of averaging over no fibers.
  const Scene scene = half_and_half("lone", 1);
  const Params P = make_params(scene.model);
  ASSERT_EQ(P.classes[0].count, 1);
  ASSERT_EQ(P.classes[1].count, 0);
  State s = random_suspension(P, 1);
  const TrajectoryAnalysis a = test::analyse_frozen("polydisperse_lone", P, scene.text, s, 2);
  ASSERT_EQ(a.classes.size(), 2u);
  EXPECT_EQ(a.classes[1].fibers, 0);
  EXPECT_DOUBLE_EQ(a.classes[0].n_c.mean, 0.0);
  const std::string summary = summary_text(a);
  EXPECT_NE(summary.find("class 1       N_seg 4, no fibers"), std::string::npos) << summary;
}

}  // namespace
}  // namespace flocsim
