// The reference of the neighbour-search tests: every pair i < j of `centres` within `cutoff`
// through the Lees–Edwards minimum image, by brute force, computed exactly as the cell list
// computes each separation (the same box.minimum_image call), so comparisons are bitwise.
#pragma once

#include <vector>

#include "dynamics/box.h"
#include "dynamics/cell_list.h"

namespace flocsim::test {

inline std::vector<NeighbourPair> brute_force_pairs(const LeesEdwardsBox& box,
                                                    const std::vector<Vec3>& centres,
                                                    double cutoff) {
  std::vector<NeighbourPair> pairs;
  const int count = static_cast<int>(centres.size());
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      int nz = 0;
      const Vec3 separation = box.minimum_image(centres[j] - centres[i], &nz);
      if (separation.squaredNorm() <= cutoff * cutoff) pairs.push_back({i, j, nz, separation});
    }
  }
  return pairs;
}

}  // namespace flocsim::test
