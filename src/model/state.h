// Mutable simulation state: segment centres and orientations, contiguous per fiber.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace flocsim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Segment i of fiber f is index f * N_seg + i; segments of a fiber are consecutive in chain
// order. Rotation R(q) has columns (e1, e2, p), p the segment axis. Positions keep each fiber
// contiguous (no per-segment wrapping); the fiber's centre of mass lies in [0, side)^3.
struct State {
  int segments_per_fiber = 1;
  std::vector<Vec3> r;  // segment centres [b]          (N_fib * N_seg)
  std::vector<Quat> q;  // unit quaternions, body->lab  (N_fib * N_seg)
  double strain = 0.0;  // gamma = gammadot t = step * dt
  std::int64_t step = 0;

  int segments() const { return static_cast<int>(r.size()); }
  int fibers() const { return segments() / segments_per_fiber; }
  int fiber_of(int seg) const { return seg / segments_per_fiber; }
  int first_segment(int fiber) const { return fiber * segments_per_fiber; }
};

inline Vec3 axis(const Quat& q) { return q * Vec3::UnitZ(); }

// Centre of mass of one fiber (mean of its segment centres: equal segments).
Vec3 fiber_center(const State& s, int fiber);

}  // namespace flocsim
