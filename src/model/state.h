// Mutable simulation state: segment centres and orientations, contiguous per fiber.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace flocsim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Segments of a fiber are consecutive in chain order, fiber after fiber. Rotation R(q) has
// columns (e1, e2, p), p the segment axis. Positions keep each fiber contiguous (no per-segment
// wrapping); the fiber's centre of mass lies in [0, side)^3.
//
// The layout: with segments_per_fiber > 0 every fiber has that many segments (segment i of
// fiber f is f N_seg + i), the monodisperse case, which needs no tables. A polydisperse state
// (fibers of different lengths, model/params.h FiberClass) sets segments_per_fiber = 0 and keeps
// the first segment of each fiber in fiber_start (N_fib + 1 entries, the last = segments()) and
// the fiber of each segment in segment_fiber; set_fiber_lengths() fills both.
struct State {
  int segments_per_fiber = 1;
  std::vector<int> fiber_start;    // polydisperse only: first segment of each fiber, then the end
  std::vector<int> segment_fiber;  // polydisperse only: fiber of each segment
  std::vector<Vec3> r;  // segment centres [b]          (sum of N_seg over the fibers)
  std::vector<Quat> q;  // unit quaternions, body->lab  (same)
  double strain = 0.0;  // gamma = gammadot t = step * dt
  std::int64_t step = 0;

  int segments() const { return static_cast<int>(r.size()); }
  bool uniform() const { return segments_per_fiber > 0; }
  int fibers() const {
    return uniform() ? segments() / segments_per_fiber
                     : static_cast<int>(fiber_start.size()) - 1;
  }
  int fiber_of(int seg) const { return uniform() ? seg / segments_per_fiber : segment_fiber[seg]; }
  int first_segment(int fiber) const {
    return uniform() ? fiber * segments_per_fiber : fiber_start[fiber];
  }
  int end_segment(int fiber) const { return first_segment(fiber) + segments_of(fiber); }
  int segments_of(int fiber) const {
    return uniform() ? segments_per_fiber : fiber_start[fiber + 1] - fiber_start[fiber];
  }
  // Joints of the fibers before `fiber` (each fiber of n segments has n - 1): where its joint
  // rows start, in units of rows per joint.
  int joints_before(int fiber) const { return first_segment(fiber) - fiber; }

  // The layout of fibers of these segment counts (each >= 1): uniform when they are all equal,
  // else the tables. Does not touch r and q.
  void set_fiber_lengths(std::span<const int> segments_of_fiber);
  // Segment counts of every fiber, in order.
  std::vector<int> fiber_lengths() const;
  // Whether `other` lays its segments out in the same fibers.
  bool same_layout(const State& other) const;
};

// The common segment count of fibers of these lengths, or 0 if they differ (or there are none).
int common_fiber_length(std::span<const int> segments_of_fiber);

inline Vec3 axis(const Quat& q) { return q * Vec3::UnitZ(); }

// Centre of mass of one fiber (mean of its segment centres: equal segments).
Vec3 fiber_center(const State& s, int fiber);

}  // namespace flocsim
