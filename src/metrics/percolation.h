// Whether a floc is connected to its own periodic images (percolates through the box).
//
// A floc that percolates spans the box: the contacts tie it to its own images, so instead of
// rotating and translating as a free body in the shear flow it is a network sheared by them,
// and its contacts are pressed together by the flow without end. The paper's Fig. 3(a) floc is
// one of two in its box (free); a floc that percolates says the box is too small to hold it.
//
// Method: walk each floc's contact graph, carrying every fiber's unwrapped centre of mass
// (the previous fiber's, plus the minimum-image vector of the contact between their segments).
// Reaching a fiber a second time at a different lattice image means a closed loop of contacts
// through the periodic boundary; the image difference says along which axes.
#pragma once

#include <array>
#include <vector>

#include "dynamics/box.h"
#include "dynamics/contacts.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

struct FlocPercolation {
  std::vector<int> floc_of_fiber;          // as find_flocs(); -1: touches no other fiber
  std::vector<int> sizes;                  // fibers per floc, by id (largest first)
  std::vector<std::array<bool, 3>> spans;  // per floc: connected to its image along x, y, z
  // Per fiber: its centre of mass as the walk reached it from its floc's first fiber (the image
  // of the first path; the stored centre for fibers in no floc) [b].
  std::vector<Vec3> unwrapped;
  bool largest_spans() const { return !spans.empty() && (spans[0][0] || spans[0][1] || spans[0][2]); }
};

// Floc spanning from given contacts (geometry of NeighborSearch::find: seg_a, seg_b).
FlocPercolation floc_percolation(const State& s, const LeesEdwardsBox& box,
                                 const std::vector<Contact>& contacts);

// The same with the contacts of the state found here.
FlocPercolation floc_percolation(const Params& P, const State& s, const LeesEdwardsBox& box);

}  // namespace flocsim
