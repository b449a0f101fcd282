// One snapshot as the renderer sees it: segment poses, box and ids (DESIGN §6 trajectory layout).
// Lengths in units of the fiber radius b = 1.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace flocsim::render {

// Segment i is a spherocylinder of radius `radius` whose cylinder runs from
// position[i] - l p to position[i] + l p, with l = segment_half_length and p = orientation[i] e_z.
// Segments of a fiber are consecutive; each fiber is contiguous with its centre of mass inside
// [0, box_edges). Lees–Edwards: the z+ image of the box is shifted by le_offset in x.
struct Frame {
  std::vector<Eigen::Vector3d> position;                // segment centres [b]        (N_seg)
  std::vector<Eigen::Quaterniond> orientation;          // unit, body -> lab          (N_seg)
  std::vector<int> fiber_index;                         // fiber of each segment      (N_seg)
  Eigen::Vector3d box_edges = Eigen::Vector3d::Ones();  // box side lengths [b]
  double le_offset = 0.0;                               // x shift of the z+ image [b]
  double segment_half_length = 1.0;                     // l [b]
  double radius = 1.0;                                  // b
  std::vector<int> floc_id;  // per fiber, -1 = isolated; may be empty (N_fib)
  std::vector<int> fiber_class;  // per fiber, a polydisperse run's class; may be empty (N_fib)
};

// Number of fibers (largest fiber_index + 1). Throws std::invalid_argument naming the field when
// the arrays disagree in size, a fiber is not contiguous, or a length is not positive.
int validate_frame(const Frame& frame);

}  // namespace flocsim::render
