// Image regression: small deterministic scenes against reference PNGs in tests/data/render/.
//
// Figures: the fraction of pixels whose largest channel differs by more than 16/255, and the RMSE
// over all channels. On the Mesa that made the references both are 0. The thresholds (1% of the
// pixels, RMSE 0.02) absorb what another llvmpipe build may round differently along edges, while
// a moved camera, a lost fiber or a wrong colour exceeds them (checked by ThresholdsCatchAChange).
//
// FLOCSIM_UPDATE_REFERENCES=1 rewrites the references instead of comparing; look at them before
// committing. On failure the actual and difference images are written beside the build.
//
// SameBytesOnTwoThreads runs this executable again with llvmpipe on two threads (Mesa takes the
// count once per process) and requires byte-identical pictures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "render/image_diff.h"
#include "render/png.h"
#include "render/renderer.h"

namespace flocsim::render {
namespace {

constexpr double max_fraction_over_16 = 0.01;
constexpr double max_rmse = 0.02;

// A fiber of `segments` segments of half-length l starting at `start` along `axis`, each joint
// bending by `bend` [rad] about `bend_axis`: r_{i+1} = r_i + l p_i + l p_{i+1}.
void add_fiber(Frame& frame, Eigen::Vector3d start, Eigen::Vector3d axis, int segments, double bend,
               const Eigen::Vector3d& bend_axis) {
  const int fiber = frame.fiber_index.empty() ? 0 : frame.fiber_index.back() + 1;
  const double l = frame.segment_half_length;
  Eigen::Vector3d p = axis.normalized();
  Eigen::Vector3d r = start + l * p;
  const Eigen::AngleAxisd joint(bend, bend_axis.normalized());
  for (int s = 0; s < segments; ++s) {
    frame.position.push_back(r);
    frame.orientation.push_back(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), p));
    frame.fiber_index.push_back(fiber);
    const Eigen::Vector3d next = joint * p;
    r += l * p + l * next;
    p = next;
  }
}

// Six bent fibers spanning most of the box, so they fill the frame.
Frame few_fibers() {
  Frame frame;
  frame.box_edges = Eigen::Vector3d(24, 24, 24);
  frame.segment_half_length = 2.2;
  frame.radius = 1.0;
  add_fiber(frame, {2, 4, 3}, {1, 0.3, 0.4}, 5, 0.2, {0, 0, 1});
  add_fiber(frame, {20, 2, 4}, {-0.4, 1, 0.5}, 5, 0.25, {1, 0, 0});
  add_fiber(frame, {3, 20, 21}, {1, -0.5, -0.5}, 5, -0.2, {0, 1, 1});
  add_fiber(frame, {12, 14, 2}, {0.1, -0.1, 1}, 5, 0.2, {1, 1, 0});
  add_fiber(frame, {22, 21, 13}, {-1, -0.4, 0.2}, 5, 0.3, {0, 0, 1});
  add_fiber(frame, {3, 10, 14}, {0.6, 0.8, 0}, 4, 0.0, {0, 0, 1});
  return frame;
}

// One fiber leaves through the top face and one through the right face; with a Lees–Edwards
// offset their images re-enter at the bottom (shifted in x) and at the left.
Frame lees_edwards_wrap() {
  Frame frame;
  frame.box_edges = Eigen::Vector3d(30, 30, 30);
  frame.segment_half_length = 2.5;
  frame.le_offset = 9.0;
  add_fiber(frame, {10, 15, 18}, {0.3, 0, 1}, 4, 0.2, {0, 1, 0});
  add_fiber(frame, {18, 10, 12}, {1, 0.2, -0.2}, 4, -0.15, {0, 0, 1});
  return frame;
}

Frame flocs() {
  Frame frame = few_fibers();
  frame.floc_id = {0, 0, 1, -1, 1, -1};
  return frame;
}

struct Scene {
  std::string name;
  Frame frame;
  RenderOptions options;
};

Scene scene(const std::string& name) {
  RenderOptions options;
  options.width = options.height = 160;
  if (name == "few_fibers_iso") {
    options.width = options.height = 192;
    options.caption = {"few fibers", "strain 1.25"};
    return {name, few_fibers(), options};
  }
  if (name == "lees_edwards_wrap") {
    options.view = View::flow_gradient;
    options.periodic_images = true;
    return {name, lees_edwards_wrap(), options};
  }
  if (name == "box_only") {
    options.width = options.height = 128;
    Frame empty;
    empty.box_edges = Eigen::Vector3d(30, 20, 10);
    return {name, empty, options};
  }
  if (name == "floc_colouring") {
    options.view = View::flow_vorticity;
    options.color = ColorMode::per_floc;
    return {name, flocs(), options};
  }
  if (name == "single_colour_gradient_plane") {
    options.view = View::flow_gradient;
    options.color = ColorMode::single;
    return {name, few_fibers(), options};
  }
  throw std::invalid_argument("unknown scene " + name);
}

const std::string scene_names[] = {"few_fibers_iso", "lees_edwards_wrap", "box_only",
                                   "floc_colouring", "single_colour_gradient_plane"};

// llvmpipe threads: FLOCSIM_RENDER_THREADS, default 1.
Renderer& renderer() {
  const char* threads = std::getenv("FLOCSIM_RENDER_THREADS");
  static Renderer instance(threads ? std::atoi(threads) : 1);
  return instance;
}

std::filesystem::path output_dir() {
  const std::filesystem::path dir =
      std::filesystem::path(FLOCSIM_BINARY_DIR) / "render-test-output";
  std::filesystem::create_directories(dir);
  return dir;
}

class ImageRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(ImageRegression, MatchesReference) {
  const Scene s = scene(GetParam());
  const Image actual = renderer().render(s.frame, s.options);
  const std::filesystem::path reference =
      std::filesystem::path(FLOCSIM_TEST_DATA_DIR) / "render" / (s.name + ".png");
  const char* update = std::getenv("FLOCSIM_UPDATE_REFERENCES");
  if (update && std::string(update) == "1") {
    write_png(reference.string(), actual);
    // Nothing was compared: a skip, so that an update run cannot read as a passing suite.
    GTEST_SKIP() << "updated " << reference << "; compared nothing";
  }
  ASSERT_TRUE(std::filesystem::exists(reference))
      << reference << " is missing; run with FLOCSIM_UPDATE_REFERENCES=1 to create it";
  Image diff;
  const ImageDiff d = diff_images(read_png(reference.string()), actual, &diff);
  std::printf("%s: fraction over 16/255 = %.5f (max %.2f), RMSE = %.5f (max %.2f)\n",
              s.name.c_str(), d.fraction_over_16, max_fraction_over_16, d.rmse, max_rmse);
  if (d.fraction_over_16 > max_fraction_over_16 || d.rmse > max_rmse) {
    const std::string actual_path = (output_dir() / (s.name + "-actual.png")).string();
    const std::string diff_path = (output_dir() / (s.name + "-diff.png")).string();
    write_png(actual_path, actual);
    write_png(diff_path, diff);
    ADD_FAILURE() << s.name << " differs from " << reference << "; actual image: " << actual_path
                  << ", difference image: " << diff_path;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ImageRegression, ::testing::ValuesIn(scene_names));

// The child side of SameBytesOnTwoThreads: writes every scene to FLOCSIM_RENDER_DUMP_DIR.
TEST(ImageRegression, DumpScenes) {
  const char* dir = std::getenv("FLOCSIM_RENDER_DUMP_DIR");
  if (!dir) GTEST_SKIP() << "only run by SameBytesOnTwoThreads";
  for (const std::string& name : scene_names) {
    const Scene s = scene(name);
    write_png((std::filesystem::path(dir) / (s.name + ".png")).string(),
              renderer().render(s.frame, s.options));
  }
}

TEST(ImageRegression, SameBytesOnTwoThreads) {
  if (std::getenv("FLOCSIM_RENDER_DUMP_DIR")) GTEST_SKIP() << "child process";
  const std::filesystem::path dir = output_dir() / "two_threads";
  std::filesystem::create_directories(dir);
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  const std::string command = "FLOCSIM_RENDER_THREADS=2 FLOCSIM_RENDER_DUMP_DIR='" + dir.string() +
                              "' '" + self.string() +
                              "' --gtest_filter=ImageRegression.DumpScenes > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  for (const std::string& name : scene_names) {
    const Scene s = scene(name);
    const Image one_thread = renderer().render(s.frame, s.options);
    EXPECT_TRUE(read_png((dir / (s.name + ".png")).string()) == one_thread) << s.name;
  }
}

TEST(ImageRegression, ThresholdsCatchAChange) {
  // The same scene with one fiber nudged by one radius, or coloured per fiber instead of per
  // floc, must fail the thresholds: they are not so loose that a real regression passes.
  Scene reference = scene("floc_colouring");
  const Image expected = renderer().render(reference.frame, reference.options);
  Scene moved = reference;
  for (std::size_t i = 0; i < moved.frame.position.size(); ++i)
    if (moved.frame.fiber_index[i] == 1) moved.frame.position[i].x() += moved.frame.radius;
  const ImageDiff d_moved = diff_images(expected, renderer().render(moved.frame, moved.options));
  Scene recoloured = reference;
  recoloured.options.color = ColorMode::per_fiber;
  const ImageDiff d_colour =
      diff_images(expected, renderer().render(recoloured.frame, recoloured.options));
  std::printf("moved fiber: %.5f, %.5f; per-fiber colours: %.5f, %.5f\n", d_moved.fraction_over_16,
              d_moved.rmse, d_colour.fraction_over_16, d_colour.rmse);
  EXPECT_TRUE(d_moved.fraction_over_16 > max_fraction_over_16 || d_moved.rmse > max_rmse);
  EXPECT_TRUE(d_colour.fraction_over_16 > max_fraction_over_16 || d_colour.rmse > max_rmse);
}

}  // namespace
}  // namespace flocsim::render
