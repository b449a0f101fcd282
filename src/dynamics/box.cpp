#include "dynamics/box.h"

namespace flocsim {

void wrap_fibers(const LeesEdwardsBox& box, State& s) {
  for (int f = 0; f < s.fibers(); ++f) {
    const Vec3 shift = box.wrap_shift(fiber_center(s, f));
    if (shift.isZero(0.0)) continue;
    for (int i = s.first_segment(f); i < s.end_segment(f); ++i) s.r[i] += shift;
  }
}

}  // namespace flocsim
