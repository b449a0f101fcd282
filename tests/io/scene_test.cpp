// Scene files: defaults, overrides, every class of error message, and the shipped scenes.
#include "io/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

namespace flocsim {
namespace {

// Runs `parse` and returns the SceneError it throws; fails the test if it does not throw.
template <class F>
SceneError error_of(F parse) {
  try {
    parse();
  } catch (const SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no SceneError thrown";
  return SceneError("", "", "", "", "");
}

// The message names where, which key, which value and what is allowed.
void expect_message(const SceneError& e, const std::string& where, const std::string& key,
                    const std::string& value, const std::string& allowed) {
  const std::string m = e.what();
  EXPECT_EQ(e.where(), where) << m;
  EXPECT_EQ(e.key(), key) << m;
  EXPECT_EQ(e.value(), value) << m;
  EXPECT_NE(m.find(where + ": "), std::string::npos) << m;
  if (!key.empty()) {
    EXPECT_NE(m.find(key), std::string::npos) << m;
  }
  if (!value.empty()) {
    EXPECT_NE(m.find(value), std::string::npos) << m;
  }
  EXPECT_NE(m.find("allowed: "), std::string::npos) << m;
  EXPECT_NE(m.find(allowed), std::string::npos) << m;
}

TEST(Scene, EmptyTextGivesTheDocumentedDefaults) {
  const Scene s = parse_scene("", "cases/empty.toml");
  const ModelSpec d;
  EXPECT_EQ(s.name, "empty");
  EXPECT_EQ(s.model.segments, d.segments);
  EXPECT_EQ(s.model.aspect_ratio, d.aspect_ratio);
  EXPECT_EQ(s.model.stiffness, d.stiffness);
  EXPECT_EQ(s.model.joint, d.joint);
  EXPECT_EQ(s.model.concentration, d.concentration);
  EXPECT_EQ(s.model.mu_stat, d.mu_stat);
  EXPECT_EQ(s.model.dt, d.dt);
  EXPECT_EQ(s.model.seed, d.seed);
  EXPECT_EQ(s.run.frame_every, 1.0);
  EXPECT_EQ(s.run.checkpoint_every, 10.0);
  EXPECT_EQ(s.run.threads, 1);
  EXPECT_FALSE(s.analysis.from_strain.has_value());
  EXPECT_DOUBLE_EQ(analysis_from_strain(s), d.strain * 2.0 / 3.0);
  EXPECT_EQ(s.analysis.bin_width, 0.02);
  EXPECT_EQ(s.analysis.g_threshold, 3.0);
  EXPECT_EQ(s.render.snapshots, SnapshotPolicy::last);
  EXPECT_EQ(s.render.view, View::iso);
}

TEST(Scene, DefaultSceneTextListsEveryKeyAndParsesToTheDefaults) {
  const std::string text = default_scene_text();
  for (const char* key : {"segments",
                          "aspect_ratio",
                          "stiffness",
                          "stiffness_hard",
                          "twist_ratio",
                          "theta_eq",
                          "phi_eq",
                          "joint",
                          "equivalent_aspect_ratio",
                          "concentration",
                          "box",
                          "fibers",
                          "mu_stat",
                          "mu_kin",
                          "repulsion",
                          "decay",
                          "range",
                          "attraction",
                          "attraction_decay",
                          "dt",
                          "strain",
                          "flow",
                          "frame_every",
                          "checkpoint_every",
                          "threads",
                          "integrator",
                          "kinetic_law",
                          "seed",
                          "drift_beta",
                          "max_approach",
                          "from_strain",
                          "bin_width",
                          "g_threshold",
                          "snapshots",
                          "view",
                          "color",
                          "width",
                          "height",
                          "out_dir",
                          "[fiber]",
                          "[suspension]",
                          "[contact]",
                          "[run]",
                          "[analysis]",
                          "[render]"}) {
    const std::string k = key;
    EXPECT_TRUE(text.find("\n" + k + " = ") != std::string::npos ||
                text.find("\n# " + k + " = ") != std::string::npos ||
                text.find(k + "\n") != std::string::npos)
        << key;
  }
  const Scene parsed = parse_scene(text, "defaults.toml");
  const Scene empty = parse_scene("name = \"default\"", "defaults.toml");
  EXPECT_EQ(format_scene(parsed), format_scene(empty));
}

TEST(Scene, FormatSceneRoundTripsEveryValue) {
  const Scene s = parse_scene(R"(
name = "odd \"case\""
description = "two\nlines"
[fiber]
segments = 7
aspect_ratio = 80.5
stiffness = 1e-5
joint = "pin"
theta_eq = 0.1
[suspension]
fibers = 12
[contact]
mu_kin = 200
kinetic_law = "no_reversal"
[run]
dt = 0.000123456789
strain = 3
integrator = "heun"
flow = "quiescent"
seed = 1234567890123
[analysis]
from_strain = 1.5
[render]
view = "flow-vorticity"
color = "single"
out_dir = "pics"
)",
                              "odd.toml");
  const Scene back = parse_scene(format_scene(s), "formatted.toml");
  EXPECT_EQ(format_scene(back), format_scene(s));
  EXPECT_EQ(back.name, "odd \"case\"");
  EXPECT_EQ(back.description, "two\nlines");
  EXPECT_EQ(back.model.dt, 0.000123456789);
  EXPECT_EQ(back.model.stiffness, 1e-5);
  EXPECT_EQ(back.model.joint, JointType::pin);
  EXPECT_EQ(back.model.integrator, Integrator::heun);
  EXPECT_EQ(back.model.kinetic_law, KineticLaw::no_reversal);
  EXPECT_EQ(back.model.shear_rate, 0.0);
  EXPECT_EQ(back.model.seed, 1234567890123u);
  EXPECT_EQ(back.analysis.from_strain, 1.5);
  EXPECT_EQ(back.render.view, View::flow_vorticity);
  EXPECT_EQ(back.render.out_dir, "pics");
}

TEST(Scene, IntegersAreAcceptedWhereNumbersAreExpected) {
  const Scene s = parse_scene("[fiber]\nstiffness = 1\n[run]\nstrain = 20\n", "int.toml");
  EXPECT_EQ(s.model.stiffness, 1.0);
  EXPECT_EQ(s.model.strain, 20.0);
}

TEST(Scene, OverridesReplaceFileValuesAndAddMissingKeys) {
  const Scene s =
      parse_scene("[fiber]\nstiffness = 0.05\njoint = \"ball\"\n", "o.toml",
                  {"fiber.stiffness=0.0005", "fiber.joint=pin", "run.seed = 7",
                   "render.view=\"flow-gradient\"", "name=my run", "analysis.from_strain=4"});
  EXPECT_EQ(s.model.stiffness, 0.0005);
  EXPECT_EQ(s.model.joint, JointType::pin);
  EXPECT_EQ(s.model.seed, 7u);
  EXPECT_EQ(s.render.view, View::flow_gradient);
  EXPECT_EQ(s.name, "my run");
  EXPECT_EQ(s.analysis.from_strain, 4.0);
  EXPECT_EQ(s.overrides.size(), 6u);
  EXPECT_EQ(s.text, "[fiber]\nstiffness = 0.05\njoint = \"ball\"\n");

  const Scene quoted = parse_scene("", "o.toml", {"fiber.joint=\"pin\""});
  EXPECT_EQ(quoted.model.joint, JointType::pin);
  const Scene later_wins = parse_scene("", "o.toml", {"run.seed=3", "run.seed=4"});
  EXPECT_EQ(later_wins.model.seed, 4u);
}

TEST(SceneError, UnknownKeyNamesLineKeyValueAndTheKeysOfItsSection) {
  const SceneError e =
      error_of([] { parse_scene("[fiber]\nsegments = 5\nstifness = 0.1\n", "cases/typo.toml"); });
  expect_message(e, "cases/typo.toml:3", "fiber.stifness", "0.1", "keys of [fiber]: segments");
  EXPECT_NE(std::string(e.what()).find("did you mean fiber.stiffness?"), std::string::npos)
      << e.what();
}

TEST(SceneError, KeyInTheWrongSectionSuggestsTheRightOne) {
  const SceneError e = error_of([] { parse_scene("[fiber]\nconcentration = 20\n", "wrong.toml"); });
  expect_message(e, "wrong.toml:2", "fiber.concentration", "20", "stiffness");
  EXPECT_NE(std::string(e.what()).find("did you mean suspension.concentration?"), std::string::npos)
      << e.what();
}

TEST(SceneError, UnknownSectionNamesItsLineAndTheSections) {
  const SceneError e = error_of(
      [] { parse_scene("name = \"x\"\n\n[fibre]\nsegments = 5\n", "cases/section.toml"); });
  expect_message(e, "cases/section.toml:3", "[fibre]", "", "[fiber], [classes], [suspension], [contact]");
  EXPECT_NE(std::string(e.what()).find("unknown section"), std::string::npos) << e.what();
}

TEST(SceneError, WrongTypeNamesTheTypeAndWhatIsAllowed) {
  const SceneError number =
      error_of([] { parse_scene("[fiber]\n\nstiffness = \"soft\"\n", "type.toml"); });
  expect_message(number, "type.toml:3", "fiber.stiffness", "\"soft\"", "a number");
  EXPECT_NE(std::string(number.what()).find("wrong type (a string)"), std::string::npos);

  const SceneError integer =
      error_of([] { parse_scene("[fiber]\nsegments = 5.5\n", "type.toml"); });
  expect_message(integer, "type.toml:2", "fiber.segments", "5.5", "an integer");

  const SceneError choice = error_of([] { parse_scene("[fiber]\njoint = 2\n", "type.toml"); });
  expect_message(choice, "type.toml:2", "fiber.joint", "2", "one of \"ball\", \"pin\"");

  const SceneError section = error_of([] { parse_scene("fiber = 3\n", "type.toml"); });
  expect_message(section, "type.toml:1", "fiber", "3", "a table [fiber]");
}

TEST(SceneError, OutOfRangeNamesLineKeyValueAndRange) {
  const SceneError frame = error_of([] { parse_scene("[run]\nframe_every = -1\n", "range.toml"); });
  expect_message(frame, "range.toml:2", "run.frame_every", "-1", "a strain > 0");

  const SceneError choice =
      error_of([] { parse_scene("[fiber]\njoint = \"hinge\"\n", "range.toml"); });
  expect_message(choice, "range.toml:2", "fiber.joint", "\"hinge\"", "one of \"ball\", \"pin\"");
  const SceneError law =
      error_of([] { parse_scene("[contact]\nkinetic_law = \"capped\"\n", "range.toml"); });
  expect_message(law, "range.toml:2", "contact.kinetic_law", "\"capped\"",
                 "one of \"eq7\", \"no_reversal\"");

  const SceneError threads = error_of([] { parse_scene("[run]\nthreads = 0\n", "range.toml"); });
  expect_message(threads, "range.toml:2", "run.threads", "0", "an integer in [1, 1024]");

  const SceneError window = error_of(
      [] { parse_scene("[run]\nstrain = 10\n[analysis]\nfrom_strain = 12\n", "range.toml"); });
  expect_message(window, "range.toml:4", "analysis.from_strain", "12.0",
                 "a strain in [0, run.strain = 10.0]");
}

TEST(SceneError, ParamErrorIsReportedAtTheLineOfItsKey) {
  const SceneError e = error_of(
      [] { parse_scene("[fiber]\nsegments = 5\n\nstiffness = -1\n", "cases/param.toml"); });
  expect_message(e, "cases/param.toml:4", "fiber.stiffness", "-1", "a number >= 0");

  const SceneError dt = error_of([] { parse_scene("[run]\ndt = 0.5\n", "cases/param.toml"); });
  expect_message(dt, "cases/param.toml:2", "run.dt", "0.5", "a number in [1e-8, 0.1]");
}

// Values that pass a plain range check but would make the run wrong: each is refused, naming
// where, the key, the value and what is allowed.
TEST(SceneError, StepCountsBeyondWhatARunCanTakeAreRefused) {
  // 1e18 / 2e-4 steps would overflow the step count (which the run loop then clamped to 1).
  const SceneError strain = error_of([] { parse_scene("[run]\nstrain = 1e18\n", "bad.toml"); });
  expect_message(strain, "bad.toml:2", "run.strain", "1e+18",
                 "at most 1e+12 steps of run.dt = 0.0002: a strain <= 2e+08");
  // Intervals are counted in the same steps, up to the same bound (1e308 overflowed the count,
  // which the run loop then clamped to one step: a frame every step).
  const SceneError frames =
      error_of([] { parse_scene("[run]\nframe_every = 1e308\n", "bad.toml"); });
  expect_message(frames, "bad.toml:2", "run.frame_every", "1e+308",
                 "a strain in (0, 1e+12 run.dt = 2e+08]");
  const SceneError checkpoints =
      error_of([] { parse_scene("[run]\ncheckpoint_every = 1e308\n", "bad.toml"); });
  expect_message(checkpoints, "bad.toml:2", "run.checkpoint_every", "1e+308",
                 "a strain in (0, 1e+12 run.dt = 2e+08]");
  // The bound follows run.dt: 1e12 steps of 1e-3.
  const SceneError long_interval = error_of(
      [] { parse_scene("[run]\ndt = 1e-3\nstrain = 1\ncheckpoint_every = 2e9\n", "bad.toml"); });
  expect_message(long_interval, "bad.toml:4", "run.checkpoint_every", "2000000000.0",
                 "a strain in (0, 1e+12 run.dt = 1e+09]");
  // A 1e-8 step to strain 1e4 is 1e12 steps: the largest run accepted.
  EXPECT_NO_THROW(parse_scene("[run]\ndt = 1e-8\nstrain = 1e4\nframe_every = 1e-8\n", "ok.toml"));
}

TEST(SceneError, TimeStepTooSmallToComputeIsRefused) {
  // At 1e-300 the 1/dt terms of the step overflow and step 1 is NaN.
  const SceneError dt = error_of([] { parse_scene("[run]\ndt = 1e-300\n", "bad.toml"); });
  expect_message(dt, "bad.toml:2", "run.dt", "1e-300", "a number in [1e-8, 0.1]");
}

TEST(SceneError, ConcentrationBeyondAFullBoxIsRefusedAsTooLarge) {
  // 1e12 * 1.5^3 fibers overflowed an int, and the message said "too small".
  const SceneError huge =
      error_of([] { parse_scene("[suspension]\nconcentration = 1e12\n", "bad.toml"); });
  expect_message(huge, "bad.toml:2", "suspension.concentration", "1000000000000",
                 "nL^3 at most");
  EXPECT_EQ(std::string(huge.what()).find("large enough"), std::string::npos) << huge.what();
  // Just above the box's volume (225^3 b^3 / (pi 150 b^3) = 24171.6 of the paper's fibers): by
  // volume. A billion fibers: by the segment bound.
  const SceneError full =
      error_of([] { parse_scene("[suspension]\nfibers = 24172\n", "bad.toml"); });
  expect_message(full, "bad.toml:2", "suspension.fibers", "24172",
                 "at most 24171 fibers in this box (fibers fill at most the box volume");
  const SceneError many = error_of(
      [] { parse_scene("[suspension]\nbox = 20\nfibers = 1000000000\n", "bad.toml"); });
  expect_message(many, "bad.toml:3", "suspension.fibers", "1000000000",
                 "at most 2e+06 fibers in this box (at most 1e+07 segments");
}

TEST(SceneError, ImageSizeBeyondTheRenderersIsRefusedBeforeTheRun) {
  const SceneError width = error_of([] { parse_scene("[render]\nwidth = 8193\n", "bad.toml"); });
  expect_message(width, "bad.toml:2", "render.width", "8193", "an integer in [16, 8192]");
  const SceneError height = error_of([] { parse_scene("[render]\nheight = 16384\n", "bad.toml"); });
  expect_message(height, "bad.toml:2", "render.height", "16384", "an integer in [16, 8192]");
  EXPECT_EQ(parse_scene("[render]\nwidth = 8192\n", "ok.toml").render.width, 8192);
}

TEST(SceneError, NameMustBeAPlainFileName) {
  // The name is the default output path <name>.h5: no directories, nothing empty.
  const std::string allowed = "a file name: not empty";
  for (const char* name : {"../x", "/tmp/x", "a/b", "", "..", ".", "a\\\\b", "tab\\there"}) {
    const std::string text = std::string("name = \"") + name + "\"\n";
    const SceneError e = error_of([&] { parse_scene(text, "bad.toml"); });
    EXPECT_EQ(e.where(), "bad.toml:1") << e.what();
    EXPECT_EQ(e.key(), "name") << e.what();
    EXPECT_NE(std::string(e.what()).find(allowed), std::string::npos) << e.what();
  }
  const SceneError set = error_of([] { parse_scene("", "o.toml", {"name=../up"}); });
  expect_message(set, "--set name=../up", "name", "\"../up\"", allowed);
  EXPECT_EQ(parse_scene("name = \"a b.c-d\"\n", "ok.toml").name, "a b.c-d");
}

TEST(SceneError, ParamErrorOnAKeyNotWrittenSaysDefault) {
  // 100 segments of an r_p = 75 fiber are too squat (r_e < 1); aspect_ratio keeps its default.
  const SceneError e =
      error_of([] { parse_scene("[fiber]\nsegments = 100\n", "cases/squat.toml"); });
  expect_message(e, "cases/squat.toml (default)", "fiber.aspect_ratio", "75",
                 "r_e = 0.7 r_p / N_seg > 1");
}

TEST(SceneError, ParamErrorFromAnOverrideNamesTheOverride) {
  const SceneError e =
      error_of([] { parse_scene("[contact]\nmu_stat = 20\n", "o.toml", {"contact.mu_stat=-2"}); });
  expect_message(e, "--set contact.mu_stat=-2", "contact.mu_stat", "-2", "a number >= 0, or inf");
}

TEST(Scene, StaticFrictionInfinityMeansNeverSlidesAndRoundTrips) {
  // TOML's inf (and +inf) is the paper's mu -> infinity (friction.h); format_scene writes it
  // back as inf, and the scene keys' text (`flocsim run --help`) says what it means.
  for (const char* text : {"[contact]\nmu_stat = inf\n", "[contact]\nmu_stat = +inf\n"}) {
    const Scene s = parse_scene(text, "inf.toml");
    EXPECT_EQ(s.model.mu_stat, std::numeric_limits<double>::infinity()) << text;
    const std::string formatted = format_scene(s);
    EXPECT_NE(formatted.find("mu_stat = inf\n"), std::string::npos) << formatted;
    EXPECT_EQ(parse_scene(formatted, "formatted.toml").model.mu_stat, s.model.mu_stat);
  }
  const Scene over = parse_scene("", "o.toml", {"contact.mu_stat=inf"});
  EXPECT_EQ(over.model.mu_stat, std::numeric_limits<double>::infinity());
  const std::string keys = default_scene_text();
  const auto at = keys.find("mu_stat = ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(keys.rfind("inf = contacts never slide", at), std::string::npos) << keys;
}

TEST(SceneError, StaticFrictionBelowZeroOrNotANumberIsRefused) {
  const SceneError negative =
      error_of([] { parse_scene("[contact]\nmu_stat = -1\n", "mu.toml"); });
  expect_message(negative, "mu.toml:2", "contact.mu_stat", "-1", "a number >= 0, or inf");
  const SceneError nan = error_of([] { parse_scene("[contact]\nmu_stat = nan\n", "mu.toml"); });
  expect_message(nan, "mu.toml:2", "contact.mu_stat", "nan", "a number >= 0, or inf");
  const SceneError minus_inf =
      error_of([] { parse_scene("[contact]\nmu_stat = -inf\n", "mu.toml"); });
  expect_message(minus_inf, "mu.toml:2", "contact.mu_stat", "-inf", "a number >= 0, or inf");
  // The kinetic coefficient stays finite: mu_kin |F_N| is a force that is applied.
  const SceneError kinetic =
      error_of([] { parse_scene("[contact]\nmu_kin = inf\n", "mu.toml"); });
  expect_message(kinetic, "mu.toml:2", "contact.mu_kin", "inf", "a number >= 0");
}

TEST(SceneError, BadOverrideSyntax) {
  const SceneError no_equals = error_of([] { parse_scene("", "o.toml", {"fiber.stiffness"}); });
  EXPECT_EQ(no_equals.where(), "--set fiber.stiffness");
  EXPECT_NE(std::string(no_equals.what()).find("bad override syntax"), std::string::npos);
  EXPECT_NE(std::string(no_equals.what()).find("allowed: section.key=value"), std::string::npos)
      << no_equals.what();

  const SceneError no_value = error_of([] { parse_scene("", "o.toml", {"fiber.stiffness="}); });
  expect_message(no_value, "--set fiber.stiffness=", "fiber.stiffness", "", "section.key=value");

  const SceneError bad_key = error_of([] { parse_scene("", "o.toml", {"fiber..x=1"}); });
  expect_message(bad_key, "--set fiber..x=1", "fiber..x", "1", "section.key=value");

  const SceneError bad_value = error_of([] { parse_scene("", "o.toml", {"fiber.stiffness=.5"}); });
  expect_message(bad_value, "--set fiber.stiffness=.5", "fiber.stiffness", "\".5\"", "a number");
}

TEST(SceneError, OverrideOfAnUnknownKeyOrSectionNamesTheOverride) {
  const SceneError key = error_of([] { parse_scene("", "o.toml", {"fiber.bogus=1"}); });
  expect_message(key, "--set fiber.bogus=1", "fiber.bogus", "1", "keys of [fiber]");

  const SceneError top = error_of([] { parse_scene("", "o.toml", {"stiffness=1"}); });
  expect_message(top, "--set stiffness=1", "stiffness", "1", "top-level keys name, description");
  EXPECT_NE(std::string(top.what()).find("did you mean fiber.stiffness?"), std::string::npos);

  const SceneError section = error_of([] { parse_scene("", "o.toml", {"fibre.segments=5"}); });
  EXPECT_EQ(section.where(), "--set fibre.segments=5");
  EXPECT_NE(std::string(section.what()).find("unknown section"), std::string::npos);
}

TEST(SceneError, TomlSyntaxErrorNamesLineAndColumn) {
  const SceneError e = error_of([] { parse_scene("[fiber]\nsegments = = 5\n", "syntax.toml"); });
  EXPECT_EQ(e.where().rfind("syntax.toml:2:", 0), 0u) << e.what();
  EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos) << e.what();
}

TEST(SceneError, LoadSceneNamesTheFile) {
  const std::string path = std::string(FLOCSIM_TEST_DATA_DIR) + "/io/negative_stiffness.toml";
  const SceneError e = error_of([&] { load_scene(path); });
  expect_message(e, path + ":5", "fiber.stiffness", "-0.5", "a number >= 0");

  const SceneError missing = error_of([] { load_scene("/nonexistent/scene.toml"); });
  EXPECT_EQ(missing.where(), "/nonexistent/scene.toml");
}

TEST(Scene, ShippedScenesParseAndValidate) {
  const std::filesystem::path dir = std::filesystem::path(FLOCSIM_SOURCE_DIR) / "scenes";
  for (const char* name : {"quick", "fig3a", "fig3b", "fig3c", "fig3d"}) {
    SCOPED_TRACE(name);
    const Scene s = load_scene((dir / (std::string(name) + ".toml")).string());
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.description.empty());
    EXPECT_EQ(s.model.segments, 5);
    EXPECT_EQ(s.model.aspect_ratio, 75.0);
    // The Fig. 3 runs take the 1e-3 step that the implicit joint torques allow (convergence
    // check in gallery/README.md); quick keeps the smaller default.
    EXPECT_EQ(s.model.dt, std::string(name) == "quick" ? 2e-4 : 1e-3);
    EXPECT_EQ(s.model.bending, Bending::implicit);
    EXPECT_EQ(s.model.mu_kin, 0.0);
    const Params p = make_params(s.model);
    if (std::string(name) == "quick") {
      EXPECT_EQ(p.N_fib, 30);
      EXPECT_LE(s.model.strain, 10.0);
      continue;
    }
    EXPECT_EQ(s.model.concentration, 20.0);
    // A 2 L box: in 1.5 L the Fig. 3(a) floc spans the box (gallery/README.md).
    EXPECT_EQ(s.model.box, 2.0);
    EXPECT_EQ(p.N_fib, 160);
    EXPECT_EQ(s.model.strain, 1500.0);
    EXPECT_EQ(s.run.frame_every, 5.0);
    EXPECT_NE(s.text.find("Switzer & Klingenberg"), std::string::npos);
    EXPECT_NE(s.text.find("Fig. 3"), std::string::npos);
  }
  const Scene a = load_scene((dir / "fig3a.toml").string());
  EXPECT_EQ(a.model.mu_stat, 20.0);
  EXPECT_EQ(a.model.stiffness, 0.05);
  EXPECT_EQ(a.model.theta_eq, 0.8);
  EXPECT_EQ(a.model.phi_eq, 0.7);
  const Scene b = load_scene((dir / "fig3b.toml").string());
  EXPECT_EQ(b.model.theta_eq, 0.0);
  EXPECT_EQ(b.model.phi_eq, 0.0);
  EXPECT_EQ(b.model.mu_stat, 20.0);
  const Scene c = load_scene((dir / "fig3c.toml").string());
  EXPECT_EQ(c.model.mu_stat, 0.0);
  EXPECT_EQ(c.model.stiffness, 0.05);
  const Scene d = load_scene((dir / "fig3d.toml").string());
  EXPECT_EQ(d.model.stiffness, 0.0005);
  EXPECT_EQ(d.model.theta_eq, 0.8);
}

}  // namespace
}  // namespace flocsim
