// Whole flocs for drawing: each floc's fibers moved by Lees–Edwards lattice vectors so that the
// floc is contiguous across the box faces instead of cut into pieces at opposite faces.
//
// Method: the walk of metrics/percolation.h carries every fiber's centre of mass along its
// floc's contacts from the floc's first fiber (the previous fiber's plus the minimum-image
// vector of the contact). The difference between a fiber's unwrapped and stored centre is a
// lattice vector (mx L + nz delta, my L, nz L), rounded to its integers so that it is exact.
// Then the whole floc moves by one more lattice vector that brings its centroid into the box, so
// it is drawn where it is, centred on its own fibers. A floc joined to its own image (spans) has
// no unwrapped form: its fibers keep their stored (wrapped) positions.
#pragma once

#include <array>
#include <vector>

#include "dynamics/box.h"
#include "dynamics/contacts.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

struct FlocUnwrap {
  std::vector<int> floc_of_fiber;          // as find_flocs(); -1: touches no other fiber
  std::vector<std::array<bool, 3>> spans;  // per floc: joined to its image along x, y, z
  // Per fiber: the lattice vector to add to each of its segment centres [b]; zero for isolated
  // fibers and the fibers of spanning flocs.
  std::vector<Vec3> shift;
  // Per fiber: the integers (mx, my, nz) of shift = (mx L + nz delta, my L, nz L).
  std::vector<std::array<int, 3>> image;

  bool floc_spans(int floc) const {
    const auto& s = spans[static_cast<std::size_t>(floc)];
    return s[0] || s[1] || s[2];
  }
};

// From given contacts (seg_a, seg_b of NeighborSearch::find; only the indices are used).
FlocUnwrap unwrap_flocs(const State& s, const LeesEdwardsBox& box,
                        const std::vector<Contact>& contacts);

// The same with the contacts of the state found here.
FlocUnwrap unwrap_flocs(const Params& P, const State& s, const LeesEdwardsBox& box);

}  // namespace flocsim
