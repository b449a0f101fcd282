// Contact detection: candidate segment pairs from the Lees–Edwards cell list, then the exact
// spherocylinder gap (DESIGN §4.5, §4.8).
#pragma once

#include <vector>

#include "dynamics/box.h"
#include "dynamics/cell_list.h"
#include "dynamics/contacts.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

class NeighborSearch {
 public:
  explicit NeighborSearch(const Params& P);

  // All contacts (h < h_c) between segments of different fibers and non-adjacent segments of
  // one fiber, in deterministic order (by segment pair). Fills geometry only (h, n, G, nz).
  void find(const State& s, const LeesEdwardsBox& box, std::vector<Contact>& contacts);

  // Centre-distance cut-off of candidate pairs: 2l + 2b + h_c [b].
  double cutoff() const { return cutoff_; }

 private:
  const Params& P_;
  double cutoff_;
  CellList cells_;
  std::vector<NeighbourPair> pairs_;
  std::vector<Vec3> axes_;
};

}  // namespace flocsim
