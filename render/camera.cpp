#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace flocsim::render {
namespace {

constexpr float margin = 0.05f;                                          // per side, of the image
constexpr float vertical_fov = 30.0f * std::numbers::pi_v<float> / 180;  // iso view [rad]

// Rows: right, up, -forward (OpenGL eye space looks down -z).
Eigen::Matrix4f look_along(const Eigen::Vector3f& eye, const Eigen::Vector3f& forward,
                           const Eigen::Vector3f& up_hint) {
  const Eigen::Vector3f f = forward.normalized();
  const Eigen::Vector3f right = f.cross(up_hint).normalized();
  const Eigen::Vector3f up = right.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = right.transpose();
  m.block<1, 3>(1, 0) = up.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m.block<3, 1>(0, 3) = -m.block<3, 3>(0, 0) * eye;
  return m;
}

// Eye-space depth range (distances along forward) of the corners of `box`, padded.
std::pair<float, float> depth_range(const Eigen::Matrix4f& view, const Eigen::AlignedBox3f& box) {
  float nearest = INFINITY, farthest = -INFINITY;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f corner = box.corner(Eigen::AlignedBox3f::CornerType(i));
    const float depth = -(view.block<1, 3>(2, 0).dot(corner) + view(2, 3));
    nearest = std::min(nearest, depth);
    farthest = std::max(farthest, depth);
  }
  const float pad = 0.01f * (farthest - nearest) + 1e-3f;
  return {nearest - pad, farthest + pad};
}

}  // namespace

Camera fit_camera(View view, const Eigen::Vector3d& box_edges, const Eigen::AlignedBox3f& contents,
                  int width, int height) {
  const Eigen::Vector3f edges = box_edges.cast<float>();
  const Eigen::Vector3f centre = 0.5f * edges;
  const float aspect = float(width) / float(height);
  const float fill = 1.0f - 2.0f * margin;  // share of the image the box may span
  Eigen::AlignedBox3f scene = contents;
  scene.extend(Eigen::Vector3f::Zero()).extend(edges);

  Camera camera;
  if (view == View::iso) {
    // Azimuth 35 degrees from -y towards +x, elevation 25 degrees: flow mostly left to right.
    const float azimuth = 35.0f * std::numbers::pi_v<float> / 180;
    const float elevation = 25.0f * std::numbers::pi_v<float> / 180;
    const Eigen::Vector3f to_eye(std::sin(azimuth) * std::cos(elevation),
                                 -std::cos(azimuth) * std::cos(elevation), std::sin(elevation));
    camera.forward = -to_eye;
    const Eigen::Matrix4f rotation =
        look_along(Eigen::Vector3f::Zero(), camera.forward, Eigen::Vector3f::UnitZ());
    const float tan_y = std::tan(0.5f * vertical_fov), tan_x = tan_y * aspect;
    // Smallest eye distance D from the centre at which every box corner projects inside the
    // margin: a corner at (u, v) across and s beyond the centre needs |u| <= (D + s) tan_x fill.
    float distance = 0.0f;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3f c =
          rotation.block<3, 3>(0, 0) * (Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), edges)
                                            .corner(Eigen::AlignedBox3f::CornerType(i)) -
                                        centre);
      const float beyond = -c.z();
      distance = std::max({distance, std::abs(c.x()) / (tan_x * fill) - beyond,
                           std::abs(c.y()) / (tan_y * fill) - beyond});
    }
    camera.eye = centre + distance * to_eye;
    camera.view = look_along(camera.eye, camera.forward, Eigen::Vector3f::UnitZ());
    auto [z_near, z_far] = depth_range(camera.view, scene);
    z_near = std::max(z_near, 1e-3f * z_far);  // contents behind the eye are not drawn
    camera.projection = Eigen::Matrix4f::Zero();
    camera.projection(0, 0) = 1.0f / tan_x;
    camera.projection(1, 1) = 1.0f / tan_y;
    camera.projection(2, 2) = -(z_far + z_near) / (z_far - z_near);
    camera.projection(2, 3) = -2.0f * z_far * z_near / (z_far - z_near);
    camera.projection(3, 2) = -1.0f;
    // Perspective makes the near half of the box look larger: shift and scale the window (an
    // off-axis frustum) so the projected box is centred and touches the margin.
    Eigen::AlignedBox2f window;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3f corner = Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), edges)
                                         .corner(Eigen::AlignedBox3f::CornerType(i));
      const Eigen::Vector4f clip = camera.projection * camera.view * corner.homogeneous();
      window.extend(Eigen::Vector2f(clip.head<2>() / clip.w()));
    }
    const float zoom = std::min(2.0f * fill / window.sizes().x(), 2.0f * fill / window.sizes().y());
    const Eigen::Vector2f shift = window.center();
    for (int row = 0; row < 2; ++row)
      camera.projection.row(row) =
          zoom * (camera.projection.row(row) - shift[row] * camera.projection.row(3));
    camera.pixel_size = 2.0f * distance * tan_y / (zoom * float(height));
    return camera;
  }

  const bool gradient_plane = view == View::flow_gradient;
  camera.orthographic = true;
  camera.forward = gradient_plane ? Eigen::Vector3f(0, 1, 0) : Eigen::Vector3f(0, 0, -1);
  const Eigen::Vector3f up = gradient_plane ? Eigen::Vector3f(0, 0, 1) : Eigen::Vector3f(0, 1, 0);
  const float span_x = edges.x(), span_y = gradient_plane ? edges.z() : edges.y();
  // Half extents of the view volume: the box over `fill` of the image, matched to its aspect.
  float half_h = std::max(span_y, span_x / aspect) / (2.0f * fill);
  float half_w = half_h * aspect;
  camera.eye = centre;
  camera.view = look_along(camera.eye, camera.forward, up);
  const auto [z_near, z_far] = depth_range(camera.view, scene);
  camera.projection = Eigen::Matrix4f::Identity();
  camera.projection(0, 0) = 1.0f / half_w;
  camera.projection(1, 1) = 1.0f / half_h;
  camera.projection(2, 2) = -2.0f / (z_far - z_near);
  camera.projection(2, 3) = -(z_far + z_near) / (z_far - z_near);
  camera.pixel_size = 2.0f * half_h / float(height);
  return camera;
}

Camera fit_camera_around(View view, const Eigen::AlignedBox3f& region, int width, int height) {
  const Eigen::Vector3f origin = region.min();
  const Eigen::AlignedBox3f local(Eigen::Vector3f::Zero(), region.max() - origin);
  Camera camera = fit_camera(view, local.max().cast<double>(), local, width, height);
  Eigen::Matrix4f to_local = Eigen::Matrix4f::Identity();
  to_local.block<3, 1>(0, 3) = -origin;
  camera.view = camera.view * to_local;
  camera.eye += origin;
  return camera;
}

}  // namespace flocsim::render
