#include "dynamics/box.h"

namespace flocsim {

void wrap_fibers(const LeesEdwardsBox& box, State& s) {
  for (int f = 0; f < s.fibers(); ++f) {
    const Vec3 shift = box.wrap_shift(fiber_center(s, f));
    if (shift.isZero(0.0)) continue;
    const int first = s.first_segment(f);
    for (int i = 0; i < s.segments_per_fiber; ++i) s.r[first + i] += shift;
  }
}

}  // namespace flocsim
