// The frame as a list of capsules to draw: fiber segments, their periodic images and the box
// edges, each with its colour (DESIGN §7).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "render/frame.h"

namespace flocsim::render {

enum class ColorMode {
  per_fiber,  // golden-ratio hue by fiber index: neighbouring indices stay distinguishable
  per_floc,   // golden-ratio hue by Frame::floc_id; isolated fibers (-1) grey
  single,     // one colour for every fiber, like the paper's Fig. 3
  per_class,  // class_color(Frame::fiber_class) of a polydisperse run; one class without it
};

struct Capsule {
  Eigen::Vector3f a, b;   // ends of the cylinder axis [b]
  float radius;           // [b]
  Eigen::Vector3f color;  // linear RGB in [0, 1]
  bool clip_to_box;       // drawn only inside [0, box_edges): periodic images
};

// Colour of fiber (or floc) `index`: hue steps by the golden ratio so consecutive indices are far
// apart on the colour wheel; saturation cycles over 3 indices and value over 2, so that hues
// that come round again still differ.
Eigen::Vector3f palette_color(int index);
inline const Eigen::Vector3f isolated_color{0.62f, 0.62f, 0.62f};

// Colour of fiber class k (a polydisperse run's [classes]) and its name for a caption: a few
// strongly different colours, repeating after the last.
Eigen::Vector3f class_color(int k);
const char* class_color_name(int k);

// Every segment as a whole capsule. With periodic_images, also the segments of every image of a
// fiber, shifted by a Lees–Edwards lattice vector (i Lx + k le_offset, j Ly, k Lz), that reach
// into the box, trimmed to the box grown by the radius and marked clip_to_box. Throws
// std::invalid_argument for a malformed frame, or per_floc colouring of a frame without floc ids.
std::vector<Capsule> fiber_capsules(const Frame& frame, ColorMode mode,
                                    const Eigen::Vector3f& single_color, bool periodic_images);

// The 12 edges of the box [0, edges) as capsules of the given radius [b].
std::vector<Capsule> box_edge_capsules(const Eigen::Vector3d& edges, float radius,
                                       const Eigen::Vector3f& color);

// Axis-aligned bounds of everything the capsules cover.
Eigen::AlignedBox3f bounds(const std::vector<Capsule>& capsules);

}  // namespace flocsim::render
