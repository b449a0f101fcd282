#include "model/state.h"

#include <algorithm>

namespace flocsim {

int common_fiber_length(std::span<const int> segments_of_fiber) {
  if (segments_of_fiber.empty()) return 0;
  const int first = segments_of_fiber.front();
  return std::all_of(segments_of_fiber.begin(), segments_of_fiber.end(),
                     [&](int n) { return n == first; })
             ? first
             : 0;
}

void State::set_fiber_lengths(std::span<const int> segments_of_fiber) {
  fiber_start.clear();
  segment_fiber.clear();
  if (segments_of_fiber.empty()) {
    segments_per_fiber = 1;
    return;
  }
  segments_per_fiber = common_fiber_length(segments_of_fiber);
  if (segments_per_fiber > 0) return;
  fiber_start.reserve(segments_of_fiber.size() + 1);
  fiber_start.push_back(0);
  for (std::size_t f = 0; f < segments_of_fiber.size(); ++f) {
    fiber_start.push_back(fiber_start.back() + segments_of_fiber[f]);
    segment_fiber.insert(segment_fiber.end(), segments_of_fiber[f], static_cast<int>(f));
  }
}

std::vector<int> State::fiber_lengths() const {
  std::vector<int> n(static_cast<std::size_t>(fibers()));
  for (int f = 0; f < fibers(); ++f) n[f] = segments_of(f);
  return n;
}

bool State::same_layout(const State& other) const {
  return segments() == other.segments() && segments_per_fiber == other.segments_per_fiber &&
         fiber_start == other.fiber_start;
}

Vec3 fiber_center(const State& s, int fiber) {
  Vec3 c = Vec3::Zero();
  const int first = s.first_segment(fiber), n = s.segments_of(fiber);
  for (int i = 0; i < n; ++i) c += s.r[first + i];
  return c / n;
}

}  // namespace flocsim
