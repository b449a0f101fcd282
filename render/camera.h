// Cameras that fit the periodic box (DESIGN §7). World axes: x flow, y vorticity, z gradient.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace flocsim::render {

enum class View {
  iso,            // perspective from the (+x, -y, +z) side, z up
  flow_gradient,  // orthographic x–z plane: x right, z up, camera on the -y side looking along +y
  flow_vorticity,  // orthographic x–y plane: x right, y up, camera above looking along -z
};

struct Camera {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();        // world -> eye
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();  // eye -> clip (OpenGL conventions)
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();             // position [b] (perspective only)
  Eigen::Vector3f forward = -Eigen::Vector3f::UnitZ();       // unit view direction (world)
  bool orthographic = false;
  float pixel_size = 1.0f;  // world length of one pixel at the box centre [b/px]
};

// Fits the box [0, box_edges) into a width x height image with a 5% margin on each side. The
// depth range covers `contents` (everything drawn, which may stick out of the box).
Camera fit_camera(View view, const Eigen::Vector3d& box_edges, const Eigen::AlignedBox3f& contents,
                  int width, int height);

// fit_camera for an arbitrary region instead of the box at the origin: frames `region` (the box
// and whatever sticks out of it) as fit_camera frames a box of the region's size.
Camera fit_camera_around(View view, const Eigen::AlignedBox3f& region, int width, int height);

}  // namespace flocsim::render
