#include "metrics/floc_cohesion.h"

#include <algorithm>
#include <vector>

namespace flocsim {

double largest_center_distance(const State& s, const LeesEdwardsBox& box) {
  std::vector<Vec3> centres;
  for (int f = 0; f < s.fibers(); ++f) centres.push_back(fiber_center(s, f));
  double largest = 0.0;
  for (std::size_t a = 0; a < centres.size(); ++a)
    for (std::size_t b = a + 1; b < centres.size(); ++b)
      largest = std::max(largest, box.minimum_image(centres[b] - centres[a]).norm());
  return largest;
}

Cohesion cohesion(const State& s, const LeesEdwardsBox& box, std::span<const SegmentPair> contacts) {
  Cohesion c;
  c.fibers = s.fibers();
  const Flocs flocs = find_flocs(c.fibers, fibers_in_contact(contacts, SegmentFibers(s)));
  c.largest_cluster = flocs.sizes.empty() ? std::min(c.fibers, 1) : flocs.sizes.front();
  c.largest_center_distance = largest_center_distance(s, box);
  return c;
}

}  // namespace flocsim
