// Image regression of the views that need the engine's floc geometry as well as the renderer:
// whole flocs (metrics/floc_unwrap.h drawn with RenderOptions::fit_contents) and the three-view
// panel (render/panel.h). References in tests/data/render/, compared as image_regression_test
// does: the fraction of pixels whose largest channel differs by more than 16/255 (at most 1%)
// and the RMSE (at most 0.02); both are 0 on the Mesa that made the references, and the
// thresholds absorb another llvmpipe's rounding along edges. FLOCSIM_UPDATE_REFERENCES=1
// rewrites the references instead of comparing.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "metrics/floc_unwrap.h"
#include "render/image_diff.h"
#include "render/panel.h"
#include "render/png.h"
#include "render/renderer.h"

namespace flocsim {
namespace {

constexpr double max_fraction_over_16 = 0.01;
constexpr double max_rmse = 0.02;

render::Renderer& renderer() {
  static render::Renderer instance(1);
  return instance;
}

// Compares with the reference `name`.png; returns false (and writes the actual image beside
// the build) when the thresholds are exceeded.
void expect_matches_reference(const std::string& name, const render::Image& actual) {
  const std::filesystem::path reference =
      std::filesystem::path(FLOCSIM_TEST_DATA_DIR) / "render" / (name + ".png");
  const char* update = std::getenv("FLOCSIM_UPDATE_REFERENCES");
  if (update && std::string(update) == "1") {
    render::write_png(reference.string(), actual);
    std::printf("updated %s\n", reference.c_str());
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(reference))
      << reference << " is missing; run with FLOCSIM_UPDATE_REFERENCES=1 to create it";
  const render::ImageDiff d = render::diff_images(render::read_png(reference.string()), actual);
  std::printf("%s: fraction over 16/255 = %.5f (max %.2f), RMSE = %.5f (max %.2f)\n", name.c_str(),
              d.fraction_over_16, max_fraction_over_16, d.rmse, max_rmse);
  if (d.fraction_over_16 > max_fraction_over_16 || d.rmse > max_rmse) {
    const std::filesystem::path dir = std::filesystem::path(FLOCSIM_BINARY_DIR) / "render-test-output";
    std::filesystem::create_directories(dir);
    const std::string actual_path = (dir / (name + "-actual.png")).string();
    render::write_png(actual_path, actual);
    ADD_FAILURE() << name << " differs from " << reference << "; actual image: " << actual_path;
  }
}

// A fiber of `segments` segments of half-length l from `start` along `axis`, each joint bending
// by `bend` [rad] about y.
void add_fiber(State& s, Vec3 start, Vec3 axis, int segments, double bend, double l) {
  Vec3 p = axis.normalized();
  Vec3 r = start + l * p;
  const Eigen::AngleAxisd joint(bend, Vec3::UnitY());
  for (int i = 0; i < segments; ++i) {
    s.r.push_back(r);
    s.q.push_back(Quat::FromTwoVectors(Vec3::UnitZ(), p));
    const Vec3 next = joint * p;
    r += l * p + l * next;
    p = next;
  }
}

constexpr double l = 2.0;       // segment half-length [b]
constexpr int segments = 3;

// A floc of five fibers climbing through the top face of a Lees–Edwards box (side 30 b, offset
// 9 b), stored the way a trajectory holds it: each fiber moved by the lattice vector that puts
// its centre in the box, so the upper fibers sit at the bottom, 9 b to the left. Plus an
// isolated fiber. Contacts: each fiber with the next, end segment to first segment.
struct PlantedFloc {
  State state;
  LeesEdwardsBox box{30.0, 9.0, 1.0};
  std::vector<Contact> contacts;
};

PlantedFloc planted_floc() {
  PlantedFloc p;
  p.state.segments_per_fiber = segments;
  for (int i = 0; i < 5; ++i)
    add_fiber(p.state, Vec3(6.0 + 2.5 * i, 12.0 + i, 22.0 + 2.4 * i), Vec3(1, 0, 0.15), segments,
              0.25 * (i % 2 ? 1 : -1), l);
  add_fiber(p.state, Vec3(4, 20, 8), Vec3(1, 0.2, -0.3), segments, 0.2, l);
  for (int f = 0; f < p.state.fibers(); ++f) {
    const Vec3 shift = p.box.wrap_shift(fiber_center(p.state, f));
    for (int i = 0; i < segments; ++i) p.state.r[std::size_t(f * segments + i)] += shift;
  }
  for (int f = 0; f + 1 < 5; ++f) {
    Contact c;
    c.n = c.G_a = c.G_b = Vec3::Zero();  // only the indices are read
    c.seg_a = f * segments + segments - 1;
    c.seg_b = (f + 1) * segments;
    p.contacts.push_back(c);
  }
  return p;
}

render::Frame to_frame(const State& s, const LeesEdwardsBox& box, const std::vector<Vec3>& shift,
                       const std::vector<int>& floc_id) {
  render::Frame frame;
  for (int i = 0; i < s.segments(); ++i) {
    frame.position.push_back(s.r[std::size_t(i)] + shift[std::size_t(s.fiber_of(i))]);
    frame.orientation.push_back(s.q[std::size_t(i)]);
    frame.fiber_index.push_back(s.fiber_of(i));
  }
  frame.box_edges = Vec3::Constant(box.side);
  frame.le_offset = box.offset;
  frame.segment_half_length = l;
  frame.floc_id = floc_id;
  return frame;
}

render::RenderOptions whole_floc_options() {
  render::RenderOptions o;
  o.width = o.height = 200;
  o.view = render::View::flow_gradient;
  o.color = render::ColorMode::per_floc;
  o.fit_contents = true;
  return o;
}

TEST(FlocViews, WholeFlocAcrossTheTopFace) {
  const PlantedFloc p = planted_floc();
  const FlocUnwrap u = unwrap_flocs(p.state, p.box, p.contacts);
  ASSERT_FALSE(u.floc_spans(0));
  const render::Frame frame = to_frame(p.state, p.box, u.shift, u.floc_of_fiber);
  expect_matches_reference("whole_floc_top_face", renderer().render(frame, whole_floc_options()));

  // The same frame drawn as stored (the floc in two pieces) must fail the comparison: the
  // reference shows the unwrapped floc, not merely the box.
  const render::Frame wrapped =
      to_frame(p.state, p.box, std::vector<Vec3>(6, Vec3::Zero()), u.floc_of_fiber);
  const render::ImageDiff d = render::diff_images(
      render::read_png((std::filesystem::path(FLOCSIM_TEST_DATA_DIR) / "render" /
                        "whole_floc_top_face.png").string()),
      renderer().render(wrapped, whole_floc_options()));
  EXPECT_GT(d.fraction_over_16, max_fraction_over_16);
}

TEST(FlocViews, PanelOfThreeViews) {
  const PlantedFloc p = planted_floc();
  const FlocUnwrap u = unwrap_flocs(p.state, p.box, p.contacts);
  const render::Frame frame =
      to_frame(p.state, p.box, std::vector<Vec3>(6, Vec3::Zero()), u.floc_of_fiber);
  render::RenderOptions o;
  o.width = o.height = 160;
  o.color = render::ColorMode::per_floc;
  o.caption = {"planted floc", "strain 0.3"};
  const render::Image panel = render::render_panel(renderer(), frame, o);
  EXPECT_GT(panel.width, 3 * o.width);
  EXPECT_GT(panel.height, o.height);
  expect_matches_reference("panel_three_views", panel);
}

}  // namespace
}  // namespace flocsim
