// Initial configurations from files (io/configuration_file.h): text and H5MD frames read back bit
// for bit, the scene's N_fib and box taken from the file, and every kind of bad file refused
// with a message that names the file, what is wrong and what is allowed.
#include "io/configuration_file.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics/initial_configuration.h"
#include "io/h5md.h"
#include "model/fiber_geometry.h"
#include "trajectory_fixture.h"

namespace flocsim {
namespace {

const std::string kFlocState = std::string(FLOCSIM_TEST_DATA_DIR) + "/fig3a_floc_state.h5";
const std::string kSmallRun = std::string(FLOCSIM_TEST_DATA_DIR) + "/metrics/small_run.h5";

bool same_bits(const State& a, const State& b) {
  return a.segments() == b.segments() && a.segments_per_fiber == b.segments_per_fiber &&
         std::memcmp(a.r.data(), b.r.data(), a.r.size() * sizeof(Vec3)) == 0 &&
         std::memcmp(a.q.data(), b.q.data(), a.q.size() * sizeof(Quat)) == 0;
}

// A scene of 5-segment fibers (r_p 75) starting from `file`, plus `more` scene text.
Scene file_scene(const std::string& file, const std::string& more = "") {
  return parse_scene("[initial]\nconfiguration = \"file\"\nfile = \"" + file + "\"\n" + more,
                     "cases/from_file.toml");
}

std::string error_of(Scene scene) {
  try {
    resolve_initial_configuration(scene);
  } catch (const ConfigurationError& e) {
    return e.what();
  }
  return "no error";
}

// The message names the file, says what is wrong and what is allowed.
void expect_refused(const Scene& scene, const std::string& file, const std::string& problem) {
  const std::string m = error_of(scene);
  EXPECT_EQ(m.rfind(file, 0), 0u) << m;
  EXPECT_NE(m.find(problem), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: "), std::string::npos) << m;
}

// 20 random fibers of the scene defaults (N_seg 5, r_p 75) in a box of 2 L, written as text.
struct TextCase {
  Params P;
  State s;
  std::string path;
};

TextCase text_case(const test::TempDir& dir, const std::string& name = "fibers.txt") {
  ModelSpec spec;
  spec.fibers = 20;
  spec.box = 2.0;
  TextCase c{make_params(spec), {}, dir.file(name)};
  c.s = random_suspension(c.P, 7);
  std::ofstream out(c.path);
  write_configuration_text(out, c.s, c.P.box_side);
  return c;
}

void write_state(const std::string& path, const State& s, double side) {
  std::ofstream out(path);
  write_configuration_text(out, s, side);
}

TEST(ConfigurationFile, TextRoundTripIsBitForBitAndFixesTheFibersAndTheBox) {
  test::TempDir dir;
  const TextCase c = text_case(dir);
  Scene scene = file_scene(c.path);
  EXPECT_EQ(scene.model.fibers, 0);      // the scene leaves N_fib and the box open
  EXPECT_EQ(scene.model.box, 1.5);
  const State s = resolve_initial_configuration(scene);
  EXPECT_TRUE(same_bits(s, c.s));
  EXPECT_EQ(s.strain, 0.0);
  EXPECT_EQ(scene.model.fibers, 20);
  EXPECT_EQ(make_params(scene.model).box_side, c.P.box_side);
  EXPECT_DOUBLE_EQ(scene.model.concentration, 20.0 / 8.0);
  // The resolved scene records them: parsed again it gives the same parameters.
  const Params again = make_params(parse_scene(format_scene(scene), "resolved").model);
  EXPECT_EQ(again.N_fib, 20);
  EXPECT_EQ(again.box_side, c.P.box_side);
  // The same values written explicitly in the scene agree.
  EXPECT_EQ(error_of(file_scene(c.path, "[suspension]\nbox = 2\nfibers = 20\n")), "no error");
}

TEST(ConfigurationFile, AxesAloneGiveUntwistedFrames) {
  // One straight fiber of 3 segments along x, given by axes; the frames are parallel-transported.
  test::TempDir dir;
  const std::string path = dir.file("axes.txt");
  std::ofstream(path) << "# a straight fiber along x\nbox 90   # [b]\n"
                         "0  25 45 45   1 0 0\n0  45 45 45  1 0 0\n0 65 45 45 1.0000001 0 0\n";
  const ConfigurationFile c = read_configuration_file(path);
  ASSERT_EQ(c.state.segments(), 3);
  EXPECT_EQ(c.state.segments_per_fiber, 3);
  EXPECT_EQ(c.box_side, 90.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR((axis(c.state.q[i]) - Vec3::UnitX()).norm(), 0.0, 1e-15);
  for (int i = 0; i < 2; ++i)
    EXPECT_LT(joint_deviation(c.state.q[i], c.state.q[i + 1], Quat::Identity()).norm(), 1e-15);
  // r_p 30, 3 segments: l = 10, so the joints close.
  Scene scene = file_scene(path, "[fiber]\nsegments = 3\naspect_ratio = 30\ntheta_eq = 0\n"
                                 "phi_eq = 0\n[suspension]\nbox = 1.5\n");
  EXPECT_NO_THROW(resolve_initial_configuration(scene));
  EXPECT_EQ(scene.model.fibers, 1);
}

TEST(ConfigurationFile, AFrameOfAFlocStartsARunBitForBit) {
  // The Fig. 3(a) floc at strain 150 (a whole strain): pressed contacts down to h = -0.09 b.
  const State stored = TrajectoryReader::open(kFlocState).read_state(0);
  const Scene original = parse_scene(TrajectoryReader::open(kFlocState).scene_text(), "stored");
  Scene scene = parse_scene(TrajectoryReader::open(kFlocState).scene_text(), "stored",
                            {"initial.configuration=file", "initial.file=" + kFlocState});
  const State s = resolve_initial_configuration(scene);
  EXPECT_TRUE(same_bits(s, stored));
  EXPECT_EQ(s.strain, 0.0);
  EXPECT_EQ(s.step, 0);
  EXPECT_EQ(make_params(scene.model).N_fib, 160);
  EXPECT_EQ(make_params(scene.model).box_side, make_params(original.model).box_side);
  // frame = 0 and frame = -1 are that one frame; frame 1 does not exist.
  scene.initial.frame = 0;
  EXPECT_TRUE(same_bits(resolve_initial_configuration(scene), stored));
  Scene beyond = parse_scene(TrajectoryReader::open(kFlocState).scene_text(), "stored",
                             {"initial.configuration=file", "initial.file=" + kFlocState,
                              "initial.frame=1"});
  expect_refused(beyond, kFlocState, "initial.frame = 1: the trajectory has 1 frame");
}

TEST(ConfigurationFile, AFrameAtAFractionalStrainIsRefused) {
  // small_run.h5 frame 8 is at strain 0.8: its Lees–Edwards offset is 0.8 of the side.
  const std::string stored = TrajectoryReader::open(kSmallRun).scene_text();
  const Scene scene = parse_scene(stored, "stored",
                                  {"initial.configuration=file", "initial.file=" + kSmallRun,
                                   "initial.frame=8"});
  expect_refused(scene, kSmallRun, "Lees-Edwards offset is 0.8");
  // Its last frame, at strain 1, is taken.
  const Scene last = parse_scene(stored, "stored",
                                 {"initial.configuration=file", "initial.file=" + kSmallRun});
  EXPECT_EQ(error_of(last), "no error");
}

TEST(ConfigurationFile, ASceneWrittenBeforeTheFileIsReadLeavesTheBoxToTheFile) {
  // What a sweep writes for each of its runs: the scene formatted before the file is read. Its
  // N_fib and box are the file's, so the written scene must not give them values.
  test::TempDir dir;
  const TextCase c = text_case(dir);
  const std::string text = format_scene(file_scene(c.path));
  EXPECT_NE(text.find("# box: from initial.file"), std::string::npos) << text;
  EXPECT_EQ(text.find("\nbox = "), std::string::npos) << text;
  Scene again = parse_scene(text, "point/scene.toml");
  const State s = resolve_initial_configuration(again);
  EXPECT_TRUE(same_bits(s, c.s));
  EXPECT_EQ(make_params(again.model).box_side, c.P.box_side);
  // A scene that sets the box keeps it in the text, and it must still agree with the file.
  const std::string set = format_scene(file_scene(c.path, "[suspension]\nbox = 1.5\n"));
  EXPECT_NE(set.find("\nbox = 1.5\n"), std::string::npos);
  expect_refused(parse_scene(set, "point/scene.toml"), c.path, "suspension.box = 1.5");
}

TEST(ConfigurationFile, TheSceneMustAgreeWithTheFile) {
  test::TempDir dir;
  const TextCase c = text_case(dir);
  expect_refused(file_scene(c.path, "[suspension]\nbox = 1.5\n"), c.path,
                 "suspension.box = 1.5 (cases/from_file.toml:5) contradicts");
  expect_refused(file_scene(c.path, "[suspension]\nfibers = 19\n"), c.path,
                 "suspension.fibers = 19");
  expect_refused(file_scene(c.path, "[suspension]\nconcentration = 20\n"), c.path,
                 "suspension.concentration = 20");
  expect_refused(file_scene(c.path, "[fiber]\nsegments = 7\n"), c.path,
                 "fibers of 5 segments, the scene has fiber.segments = 7");
  // Another aspect ratio is another segment length: the joints do not close.
  expect_refused(file_scene(c.path, "[fiber]\naspect_ratio = 60\n"), c.path,
                 "the segments are not chained end to end with half-length l = 12 b");
  // An H5MD file says its own aspect ratio and joint.
  const std::string stored = TrajectoryReader::open(kFlocState).scene_text();
  expect_refused(parse_scene(stored, "s", {"initial.configuration=file", "initial.file=" + kFlocState,
                                           "fiber.joint=pin"}),
                 kFlocState, "fiber.joint = \"ball\", the scene \"pin\"");
  expect_refused(parse_scene(stored, "s", {"initial.configuration=file", "initial.file=" + kFlocState,
                                           "fiber.aspect_ratio=70"}),
                 kFlocState, "fiber.aspect_ratio = 75, the scene 70");
}

TEST(ConfigurationFile, BadFilesAreRefusedSayingWhatIsWrong) {
  test::TempDir dir;
  const TextCase c = text_case(dir);
  const double side = c.P.box_side;

  expect_refused(file_scene(dir.file("nowhere.h5")), dir.file("nowhere.h5"),
                 "cannot open the configuration file");

  // Wrong shape: a fiber one segment short.
  {
    const std::string path = dir.file("short.txt");
    std::ostringstream text;
    write_configuration_text(text, c.s, side);
    std::string lines = text.str();
    // Drop the line of fiber 1, segment 2 (the 8th segment line; two header lines before).
    std::vector<std::string> all;
    std::istringstream in(lines);
    for (std::string line; std::getline(in, line);) all.push_back(line);
    all.erase(all.begin() + 2 + 7);
    std::ofstream out(path);
    for (const auto& line : all) out << line << "\n";
    out.close();
    expect_refused(file_scene(path), path, "fiber 1 has 4 segments where fiber 0 has 5");
    // With [classes] of 5 segments only, the same file does not fit their layout.
    expect_refused(file_scene(path, "[classes]\nfraction = [0.5, 0.5]\n"), path,
                   "segment counts are not those of the scene's [classes]");
  }
  // Segments not chained: segment 2 of fiber 3 moved by 1.5 b.
  {
    State s = c.s;
    s.r[3 * 5 + 2] += Vec3(0.0, 1.5, 0.0);
    const std::string path = dir.file("open.txt");
    write_state(path, s, side);
    expect_refused(file_scene(path), path,
                   "fiber 3: the joint between segments 1 and 2 is open by 1.5 b");
  }
  // Overlapping fibers: fiber 4 replaced by a copy of fiber 2 moved by 0.5 b (axes 0.5 b apart).
  {
    State s = c.s;
    for (int i = 0; i < 5; ++i) {
      s.r[4 * 5 + i] = s.r[2 * 5 + i] + Vec3(0.5, 0.0, 0.0);
      s.q[4 * 5 + i] = s.q[2 * 5 + i];
    }
    const std::string path = dir.file("overlap.txt");
    write_state(path, s, side);
    expect_refused(file_scene(path), path, "of fiber 4 overlap (surface gap h = -1.");
  }
  // A fiber outside the box: fiber 0 moved by one side along x.
  {
    State s = c.s;
    for (int i = 0; i < 5; ++i) s.r[i].x() += side;
    const std::string path = dir.file("outside.txt");
    write_state(path, s, side);
    expect_refused(file_scene(path), path, "fiber 0: its centre of mass (");
  }
  // Syntax: no box line, a quaternion far from unit length, a fiber index out of order.
  const auto refused_text = [&](const std::string& name, const std::string& text,
                                const std::string& problem) {
    const std::string path = dir.file(name);
    std::ofstream(path) << text;
    expect_refused(file_scene(path), path + ":", problem);
  };
  refused_text("nobox.txt", "0 1 2 3 1 0 0 0\n", "a segment before the box line");
  refused_text("quat.txt", "box 200\n0 1 2 3 1 0 0 0.1\n", "the quaternion has length 1.00499");
  refused_text("order.txt", "box 200\n0 1 2 3 1 0 0 0\n2 1 2 3 1 0 0 0\n",
               "fiber index 2 after fiber 0");
  refused_text("fields.txt", "box 200\n0 1 2 3 1 0\n", "6 fields");
  // A text file has one frame.
  {
    Scene scene = file_scene(c.path, "frame = 3\n");
    expect_refused(scene, c.path, "initial.frame = 3, but the file is configuration text");
  }
}

TEST(ConfigurationFile, InitialKeysAreCheckedWithTheScene) {
  const auto problem = [](const std::string& text) {
    try {
      parse_scene(text, "s.toml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(problem("[initial]\nconfiguration = \"file\"\n")
                .find("initial.file = \"\": no file given"),
            std::string::npos);
  EXPECT_NE(problem("[initial]\nfile = \"x.h5\"\n").find("a file is given but"),
            std::string::npos);
  EXPECT_NE(problem("[initial]\nconfiguration = \"star\"\nstar_gap = 0.33\n")
                .find("s.toml:3: initial.star_gap = 0.33"),
            std::string::npos);
  EXPECT_NE(problem("[initial]\nconfiguration = \"sphere\"\n")
                .find("one of \"random\", \"star\", \"file\""),
            std::string::npos);
  EXPECT_EQ(problem("[initial]\nconfiguration = \"star\"\nstar_gap = 0.2\n"), "no error");
}

TEST(ConfigurationFile, TheStarSceneSetsFiveFibersAndKeepsTheBox) {
  Scene scene = parse_scene(
      "[fiber]\nsegments = 7\naspect_ratio = 56\ntheta_eq = 0\nphi_eq = 0\n"
      "[suspension]\nbox = 3\n[initial]\nconfiguration = \"star\"\n",
      "star.toml");
  const State s = resolve_initial_configuration(scene);
  EXPECT_EQ(s.fibers(), 5);
  EXPECT_EQ(scene.model.fibers, 5);
  EXPECT_EQ(scene.model.box, 3.0);
  Scene contradicting = parse_scene(
      "[fiber]\nsegments = 7\naspect_ratio = 56\n[suspension]\nfibers = 6\nbox = 3\n"
      "[initial]\nconfiguration = \"star\"\n",
      "star.toml");
  const std::string m = error_of(contradicting);
  EXPECT_NE(m.find("initial.configuration = \"star\": suspension.fibers = 6 (star.toml:5)"),
            std::string::npos)
      << m;
}

}  // namespace
}  // namespace flocsim
