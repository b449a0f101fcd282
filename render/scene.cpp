#include "render/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flocsim::render {
namespace {

// Trims the axis [a, b] to the part inside `reach` (the box grown by the radius); false if none
// is left. The trimmed capsule still holds every point of the original that lies in the box (such
// a point is within one radius of an axis point inside `reach`), and its new end caps lie outside
// the box, so the cut image looks the same at a fraction of the fragments.
bool clip_axis(Eigen::Vector3f& a, Eigen::Vector3f& b, const Eigen::AlignedBox3f& reach) {
  const Eigen::Vector3f d = b - a;
  float t0 = 0.0f, t1 = 1.0f;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0f) {
      if (a[k] < reach.min()[k] || a[k] > reach.max()[k]) return false;
      continue;
    }
    float enter = (reach.min()[k] - a[k]) / d[k], leave = (reach.max()[k] - a[k]) / d[k];
    if (enter > leave) std::swap(enter, leave);
    t0 = std::max(t0, enter);
    t1 = std::min(t1, leave);
  }
  if (t0 > t1) return false;
  const Eigen::Vector3f start = a;
  a = start + t0 * d;
  b = start + t1 * d;
  return true;
}

}  // namespace

Eigen::Vector3f palette_color(int index) {
  constexpr double golden = 0.6180339887498949;
  const double h = 6.0 * (double(index) * golden - std::floor(double(index) * golden));
  const float saturation = index % 3 == 0 ? 0.75f : index % 3 == 1 ? 0.55f : 0.9f;
  const float value = index % 2 == 0 ? 0.92f : 0.78f;
  // HSV to RGB with hue sector h in [0, 6).
  const int sector = int(h) % 6;
  const float f = float(h - std::floor(h));
  const float p = value * (1 - saturation), q = value * (1 - saturation * f),
              t = value * (1 - saturation * (1 - f));
  switch (sector) {
    case 0:
      return {value, t, p};
    case 1:
      return {q, value, p};
    case 2:
      return {p, value, t};
    case 3:
      return {p, q, value};
    case 4:
      return {t, p, value};
    default:
      return {value, p, q};
  }
}

namespace {

struct NamedColor {
  const char* name;
  Eigen::Vector3f rgb;  // linear RGB
};
const NamedColor kClassColors[] = {{"orange", {0.90f, 0.38f, 0.05f}},
                                   {"blue", {0.08f, 0.25f, 0.80f}},
                                   {"green", {0.10f, 0.55f, 0.12f}},
                                   {"purple", {0.50f, 0.12f, 0.60f}},
                                   {"yellow", {0.85f, 0.72f, 0.05f}}};

const NamedColor& named_class_color(int k) {
  constexpr int n = static_cast<int>(std::size(kClassColors));
  return kClassColors[((k % n) + n) % n];
}

}  // namespace

Eigen::Vector3f class_color(int k) { return named_class_color(k).rgb; }
const char* class_color_name(int k) { return named_class_color(k).name; }

std::vector<Capsule> fiber_capsules(const Frame& frame, ColorMode mode,
                                    const Eigen::Vector3f& single_color, bool periodic_images) {
  validate_frame(frame);
  if (mode == ColorMode::per_floc && frame.floc_id.empty())
    throw std::invalid_argument("colour per floc needs Frame::floc_id (one entry per fiber)");
  const auto half_length = float(frame.segment_half_length);
  const auto radius = float(frame.radius);
  const Eigen::Vector3f edges = frame.box_edges.cast<float>();

  std::vector<Capsule> capsules;
  capsules.reserve(frame.position.size());
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    const int fiber = frame.fiber_index[i];
    Eigen::Vector3f color = single_color;
    if (mode == ColorMode::per_fiber) color = palette_color(fiber);
    if (mode == ColorMode::per_class)
      color = class_color(frame.fiber_class.empty() ? 0 : frame.fiber_class[std::size_t(fiber)]);
    if (mode == ColorMode::per_floc) {
      const int floc = frame.floc_id[std::size_t(fiber)];
      color = floc < 0 ? isolated_color : palette_color(floc);
    }
    const Eigen::Vector3f centre = frame.position[i].cast<float>();
    const Eigen::Vector3f p =
        (frame.orientation[i].normalized() * Eigen::Vector3d::UnitZ()).cast<float>();
    capsules.push_back({centre - half_length * p, centre + half_length * p, radius, color, false});
  }
  if (!periodic_images) return capsules;

  // Images of fibers whose bounds, shifted, overlap the box; of those, the segments that reach
  // into the box. The x range of lattice indices covers le_offset anywhere in [-Lx, 2 Lx).
  const Eigen::AlignedBox3f box(Eigen::Vector3f::Zero(), edges);
  const Eigen::AlignedBox3f reach(box.min().array() - radius, box.max().array() + radius);
  const std::size_t originals = capsules.size();
  for (std::size_t first = 0; first < originals;) {
    std::size_t last = first;
    Eigen::AlignedBox3f fiber_bounds;
    while (last < originals && frame.fiber_index[last] == frame.fiber_index[first]) {
      fiber_bounds.extend(capsules[last].a).extend(capsules[last].b);
      ++last;
    }
    fiber_bounds.min().array() -= radius;
    fiber_bounds.max().array() += radius;
    for (int k = -1; k <= 1; ++k)
      for (int j = -1; j <= 1; ++j)
        for (int i = -3; i <= 3; ++i) {
          if (i == 0 && j == 0 && k == 0) continue;
          const Eigen::Vector3f shift(float(i) * edges.x() + float(k * frame.le_offset),
                                      float(j) * edges.y(), float(k) * edges.z());
          const Eigen::AlignedBox3f shifted(fiber_bounds.min() + shift, fiber_bounds.max() + shift);
          if (!shifted.intersects(box)) continue;
          for (std::size_t s = first; s < last; ++s) {
            Capsule image = capsules[s];
            image.a += shift;
            image.b += shift;
            image.clip_to_box = true;
            if (clip_axis(image.a, image.b, reach)) capsules.push_back(image);
          }
        }
    first = last;
  }
  return capsules;
}

std::vector<Capsule> box_edge_capsules(const Eigen::Vector3d& edges, float radius,
                                       const Eigen::Vector3f& color) {
  const Eigen::Vector3f e = edges.cast<float>();
  std::vector<Capsule> capsules;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      Eigen::Vector3f a = Eigen::Vector3f::Zero();
      a[u] = (corner & 1) ? e[u] : 0.0f;
      a[v] = (corner & 2) ? e[v] : 0.0f;
      Eigen::Vector3f b = a;
      b[axis] = e[axis];
      capsules.push_back({a, b, radius, color, false});
    }
  }
  return capsules;
}

Eigen::AlignedBox3f bounds(const std::vector<Capsule>& capsules) {
  Eigen::AlignedBox3f box;
  for (const Capsule& c : capsules) {
    const Eigen::Vector3f r = Eigen::Vector3f::Constant(c.radius);
    box.extend(c.a.cwiseMin(c.b) - r).extend(c.a.cwiseMax(c.b) + r);
  }
  return box;
}

}  // namespace flocsim::render
