// Renderer known answers: covered area of a capsule, picture orientation through PNG, colours,
// determinism, argument errors.
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "render/png.h"

namespace flocsim::render {
namespace {

void add_straight_fiber(Frame& frame, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis,
                        int segments) {
  const int fiber = frame.fiber_index.empty() ? 0 : frame.fiber_index.back() + 1;
  const Eigen::Vector3d p = axis.normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), p);
  for (int s = 0; s < segments; ++s) {
    frame.position.push_back(centre +
                             (2.0 * frame.segment_half_length * (s - 0.5 * (segments - 1))) * p);
    frame.orientation.push_back(q);
    frame.fiber_index.push_back(fiber);
  }
}

bool is_background(const std::uint8_t* p) {
  return p[0] == 255 && p[1] == 255 && p[2] == 255;
}

int covered_pixels(const Image& image) {
  int count = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) count += !is_background(image.pixel(x, y));
  return count;
}

// Bounding rectangle [x0, x1) x [y0, y1) of the non-background pixels, rows counted from the top.
Eigen::AlignedBox2i covered_rectangle(const Image& image) {
  Eigen::AlignedBox2i box;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (!is_background(image.pixel(x, y))) box.extend(Eigen::Vector2i(x, y));
  return box;
}

// One process, one llvmpipe thread count: every test shares this renderer.
Renderer& renderer() {
  static Renderer instance(1);
  return instance;
}

RenderOptions plain(View view, int size, int samples) {
  RenderOptions options;
  options.width = options.height = size;
  options.view = view;
  options.color = ColorMode::single;
  options.single_color = {0.2f, 0.4f, 0.8f};  // never white, even with the specular highlight
  options.draw_box = false;
  options.samples = samples;
  return options;
}

// A capsule perpendicular to the view covers the stadium 2l * 2b + pi b^2. Tilted 30 degrees and
// placed off the pixel grid so that no edge runs along pixel centres.
class CapsuleArea : public ::testing::TestWithParam<View> {};

TEST_P(CapsuleArea, MatchesTheStadiumArea) {
  Frame frame;
  frame.box_edges = Eigen::Vector3d(20, 20, 20);
  frame.segment_half_length = 5.0;
  frame.radius = 2.0;
  const bool gradient_plane = GetParam() == View::flow_gradient;
  const Eigen::Vector3d tilt = gradient_plane ? Eigen::Vector3d(std::cos(0.52), 0, std::sin(0.52))
                                              : Eigen::Vector3d(std::cos(0.52), std::sin(0.52), 0);
  add_straight_fiber(frame, {10.037, 10.021, 10.013}, tilt, 1);
  const int size = 240;
  const Camera camera = fit_camera(
      GetParam(), frame.box_edges,
      Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(20)), size, size);
  const double px = camera.pixel_size;  // [b]
  const double l = frame.segment_half_length, b = frame.radius;
  const double area = (2 * l * 2 * b + std::numbers::pi * b * b) / (px * px);  // [px^2]
  const double perimeter = (2 * 2 * l + 2 * std::numbers::pi * b) / px;        // [px]

  // One sample at each pixel centre: along smooth edges off the grid the counting errors of the
  // rim pixels largely cancel; allow 0.05 px per pixel of perimeter (about 18 px here, against
  // an expected error of order sqrt(perimeter)).
  const int centre_count = covered_pixels(renderer().render(frame, plain(GetParam(), size, 1)));
  std::printf("area %.1f px^2, perimeter %.1f px; pixel centres covered %d\n", area, perimeter,
              centre_count);
  EXPECT_NEAR(centre_count, area, 0.05 * perimeter);

  // 4x MSAA: a pixel is touched when any of its samples is covered, so the count grows by the
  // partly covered rim: between nothing and one pixel per pixel of perimeter.
  const int touched = covered_pixels(renderer().render(frame, plain(GetParam(), size, 4)));
  std::printf("4x MSAA: pixels touched %d\n", touched);
  EXPECT_GT(touched, area + 0.1 * perimeter);
  EXPECT_LT(touched, area + perimeter);
}

INSTANTIATE_TEST_SUITE_P(PlaneViews, CapsuleArea,
                         ::testing::Values(View::flow_gradient, View::flow_vorticity));

// Seen end-on a capsule's silhouette is its end circle, pi b^2; so is a sphere's (l = 0).
class EndOnDisc : public ::testing::TestWithParam<double> {};

TEST_P(EndOnDisc, CoversTheCircleArea) {
  Frame frame;
  frame.box_edges = Eigen::Vector3d(20, 20, 20);
  frame.segment_half_length = GetParam();
  frame.radius = 3.0;
  add_straight_fiber(frame, {10.03, 10.0, 10.02}, {0, 1, 0}, 1);
  const int size = 240;
  const double px = 20.0 / (0.9 * size);
  const double area = std::numbers::pi * 9.0 / (px * px),
               perimeter = 2 * std::numbers::pi * 3.0 / px;
  const int count = covered_pixels(renderer().render(frame, plain(View::flow_gradient, size, 1)));
  std::printf("l = %.1f: disc area %.1f px^2, covered %d\n", GetParam(), area, count);
  EXPECT_NEAR(count, area, 0.05 * perimeter);  // as for the stadium
}

INSTANTIATE_TEST_SUITE_P(CapsuleAndSphere, EndOnDisc, ::testing::Values(4.0, 0.0));

// In perspective a sphere seen at angle theta off the optical axis, with angular radius alpha,
// projects to an ellipse with semi-axes f [tan(theta + alpha) - tan(theta - alpha)] / 2 and
// f sin(alpha) / sqrt(cos^2 theta - sin^2 alpha), f the focal length in pixels. Off-centre
// spheres near the picture's corners also test that the proxy quads cover the silhouette.
TEST(Renderer, SphereInPerspectiveIsTheProjectedEllipse) {
  const int size = 240;
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(10, 10, 10), Eigen::Vector3d(1, 1, 19),
                                        Eigen::Vector3d(19, 19, 1), Eigen::Vector3d(19, 1, 19)}) {
    Frame frame;
    frame.box_edges = Eigen::Vector3d(20, 20, 20);
    frame.segment_half_length = 0.0;
    frame.radius = 2.5;
    add_straight_fiber(frame, centre, {0, 0, 1}, 1);
    const Camera camera =
        fit_camera(View::iso, frame.box_edges,
                   bounds(fiber_capsules(frame, ColorMode::single, {}, false)), size, size);
    const Eigen::Vector3d in_eye = (camera.view.cast<double>() * centre.homogeneous()).head<3>();
    const double theta = std::acos(-in_eye.z() / in_eye.norm());
    const double alpha = std::asin(frame.radius / in_eye.norm());
    const double f = camera.projection(1, 1) * size / 2.0;  // [px]
    const double a = 0.5 * f * (std::tan(theta + alpha) - std::tan(theta - alpha));
    const double b = f * std::sin(alpha) /
                     std::sqrt(std::pow(std::cos(theta), 2) - std::pow(std::sin(alpha), 2));
    const double area = std::numbers::pi * a * b,
                 perimeter = 2 * std::numbers::pi * std::sqrt(0.5 * (a * a + b * b));
    const int count = covered_pixels(renderer().render(frame, plain(View::iso, size, 1)));
    std::printf("sphere at (%g, %g, %g), theta %.3f: ellipse area %.1f px^2, covered %d\n",
                centre.x(), centre.y(), centre.z(), theta, area, count);
    EXPECT_NEAR(count, area, 0.05 * perimeter);
  }
}

std::string output_path(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(FLOCSIM_BINARY_DIR) / "render-test-output";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Renderer, TopOfThePngIsTheTopOfThePicture) {
  // A fiber high in z (gradient) and low in x (flow), through write_png and read_png: it must
  // land in the top-left quarter of the flow–gradient view and the top half of the iso view.
  Frame frame;
  frame.box_edges = Eigen::Vector3d(30, 30, 30);
  frame.segment_half_length = 2.0;
  add_straight_fiber(frame, {6, 15, 25}, {1, 0, 0}, 1);
  for (View view : {View::flow_gradient, View::iso}) {
    const std::string path =
        output_path(view == View::iso ? "orientation_iso.png" : "orientation_xz.png");
    write_png(path, renderer().render(frame, plain(view, 100, 4)));
    const Eigen::AlignedBox2i box = covered_rectangle(read_png(path));
    ASSERT_FALSE(box.isEmpty());
    EXPECT_LT(box.max().y(), 50) << path;
    if (view == View::flow_gradient) {
      EXPECT_LT(box.max().x(), 50) << path;
    }
  }
  // Flow–vorticity: high y is up.
  Frame high_y = frame;
  high_y.position[0] = {6, 25, 15};
  const Eigen::AlignedBox2i box =
      covered_rectangle(renderer().render(high_y, plain(View::flow_vorticity, 100, 4)));
  EXPECT_LT(box.max().y(), 50);
  EXPECT_LT(box.max().x(), 50);
}

// 120 px views of a 30 b box: 30 / (0.9 * 120) b per pixel.
constexpr double pixel_120 = 30.0 / (0.9 * 120);

// Three parallel fibers along x, 25 px apart in z, so that they sit alike on the pixel grid.
Frame three_fibers() {
  Frame frame;
  frame.box_edges = Eigen::Vector3d(30, 30, 30);
  frame.segment_half_length = 3.0;
  for (int k = -1; k <= 1; ++k)
    add_straight_fiber(frame, {15, 15, 15 + 25 * k * pixel_120}, {1, 0, 0}, 3);
  return frame;
}

TEST(Renderer, FlocColours) {
  Frame frame = three_fibers();
  frame.floc_id = {4, 4, -1};
  RenderOptions options = plain(View::flow_gradient, 120, 4);
  options.color = ColorMode::per_floc;
  const Image image = renderer().render(frame, options);
  const std::uint8_t* bottom = image.pixel(60, 60 + 25);
  const std::uint8_t* middle = image.pixel(60, 60);
  const std::uint8_t* top = image.pixel(60, 60 - 25);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(bottom[c], middle[c]) << "same floc, same colour";
  EXPECT_EQ(top[0], top[1]);  // isolated: grey
  EXPECT_EQ(top[1], top[2]);
  EXPECT_FALSE(bottom[0] == bottom[1] && bottom[1] == bottom[2]) << "a floc colour is not grey";
}

TEST(Renderer, SameInputGivesSameBytes) {
  Frame frame = three_fibers();
  frame.le_offset = 7.0;
  frame.position[0].z() = 27.0;  // crosses the top face: periodic images too
  RenderOptions options;
  options.width = options.height = 96;
  options.periodic_images = true;
  options.caption = {"determinism"};
  const Image first = renderer().render(frame, options);
  const Image second = renderer().render(frame, options);
  EXPECT_TRUE(first.rgba == second.rgba);
  // A different size in between must not leave state behind.
  RenderOptions other = options;
  other.width = 64;
  renderer().render(frame, other);
  EXPECT_TRUE(renderer().render(frame, options).rgba == first.rgba);
}

TEST(Renderer, BadArgumentsThrow) {
  const Frame frame = three_fibers();
  RenderOptions options = plain(View::iso, 0, 4);
  EXPECT_THROW(renderer().render(frame, options), std::invalid_argument);
  options = plain(View::iso, 32, 64);
  EXPECT_THROW(renderer().render(frame, options), std::invalid_argument);
  options = plain(View::iso, 32, 4);
  options.color = ColorMode::per_floc;  // frame has no floc ids
  EXPECT_THROW(renderer().render(frame, options), std::invalid_argument);
  // llvmpipe takes its thread count once per process.
  renderer();
  EXPECT_THROW(Renderer(2), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim::render
