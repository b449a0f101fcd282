#include "model/state.h"

namespace flocsim {

Vec3 fiber_center(const State& s, int fiber) {
  Vec3 c = Vec3::Zero();
  const int first = s.first_segment(fiber);
  for (int i = 0; i < s.segments_per_fiber; ++i) c += s.r[first + i];
  return c / s.segments_per_fiber;
}

}  // namespace flocsim
