// Orientation tensor <pp> (DESIGN §5, paper Fig. 12): the mean of p p^T over all segments, p the
// segment axis q * e3. Symmetric with unit trace; I/3 for isotropic orientations, and its xz
// component measures the tilt of the fibers into the gradient direction.
#pragma once

#include <span>

#include "model/state.h"

namespace flocsim {

// <pp> over the unit quaternions q (body->lab). Throws std::invalid_argument when q is empty.
Mat3 orientation_tensor(std::span<const Quat> q);

// <pp> over every segment of the state.
Mat3 orientation_tensor(const State& s);

}  // namespace flocsim
