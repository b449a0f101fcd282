// Cameras fit the box with the stated margin and orient the plane views as documented.
#include "render/camera.h"

#include <gtest/gtest.h>

namespace flocsim::render {
namespace {

// Window position [px] of world point x (y up, as OpenGL).
Eigen::Vector2f to_window(const Camera& camera, const Eigen::Vector3f& x, int w, int h) {
  const Eigen::Vector4f clip = camera.projection * camera.view * x.homogeneous();
  const Eigen::Vector2f ndc = clip.head<2>() / clip.w();
  return {0.5f * (ndc.x() + 1.0f) * float(w), 0.5f * (ndc.y() + 1.0f) * float(h)};
}

void expect_box_fits(View view, const Eigen::Vector3d& edges, int w, int h) {
  const Eigen::AlignedBox3f box(Eigen::Vector3f::Zero(), edges.cast<float>());
  const Camera camera = fit_camera(view, edges, box, w, h);
  Eigen::AlignedBox2f projected;
  for (int i = 0; i < 8; ++i)
    projected.extend(to_window(camera, box.corner(Eigen::AlignedBox3f::CornerType(i)), w, h));
  // Inside the 5% margin, and touching it on at least one axis (a fit, not just inside).
  const float tolerance = 0.01f * float(std::max(w, h));
  EXPECT_GE(projected.min().x(), 0.05f * float(w) - tolerance);
  EXPECT_GE(projected.min().y(), 0.05f * float(h) - tolerance);
  EXPECT_LE(projected.max().x(), 0.95f * float(w) + tolerance);
  EXPECT_LE(projected.max().y(), 0.95f * float(h) + tolerance);
  const bool fills_x = projected.sizes().x() > 0.9f * float(w) - 2 * tolerance;
  const bool fills_y = projected.sizes().y() > 0.9f * float(h) - 2 * tolerance;
  EXPECT_TRUE(fills_x || fills_y);
}

TEST(Camera, EveryViewFitsTheBox) {
  for (View view : {View::iso, View::flow_gradient, View::flow_vorticity}) {
    expect_box_fits(view, {100, 100, 100}, 400, 400);
    expect_box_fits(view, {200, 100, 50}, 640, 360);
  }
}

TEST(Camera, FlowGradientViewHasFlowRightAndGradientUp) {
  const Eigen::Vector3d edges(10, 10, 10);
  const Camera camera = fit_camera(
      View::flow_gradient, edges,
      Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(10)), 100, 100);
  EXPECT_TRUE(camera.orthographic);
  const Eigen::Vector2f origin = to_window(camera, {0, 5, 0}, 100, 100);
  EXPECT_GT(to_window(camera, {10, 5, 0}, 100, 100).x(), origin.x() + 80);
  EXPECT_GT(to_window(camera, {0, 5, 10}, 100, 100).y(), origin.y() + 80);
  // Box side 10 over 90% of 100 px.
  EXPECT_NEAR(camera.pixel_size, 10.0f / 90.0f, 1e-5f);
}

TEST(Camera, FlowVorticityViewHasFlowRightAndVorticityUp) {
  const Eigen::Vector3d edges(10, 10, 10);
  const Camera camera = fit_camera(
      View::flow_vorticity, edges,
      Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(10)), 100, 100);
  const Eigen::Vector2f origin = to_window(camera, {0, 0, 5}, 100, 100);
  EXPECT_GT(to_window(camera, {10, 0, 5}, 100, 100).x(), origin.x() + 80);
  EXPECT_GT(to_window(camera, {0, 10, 5}, 100, 100).y(), origin.y() + 80);
}

TEST(Camera, IsoViewKeepsGradientUp) {
  const Eigen::Vector3d edges(10, 10, 10);
  const Camera camera = fit_camera(
      View::iso, edges, Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(10)),
      100, 100);
  EXPECT_FALSE(camera.orthographic);
  EXPECT_GT(to_window(camera, {5, 5, 10}, 100, 100).y(),
            to_window(camera, {5, 5, 0}, 100, 100).y() + 30);
  EXPECT_GT(to_window(camera, {10, 5, 5}, 100, 100).x(),
            to_window(camera, {0, 5, 5}, 100, 100).x() + 30);
}

}  // namespace
}  // namespace flocsim::render
