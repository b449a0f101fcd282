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
#include <stdexcept>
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

// One floc taken out of its box, to be sheared alone (a floc's strength: how fast it loses its
// fibers in unbounded shear). Its fibers, each moved by a lattice vector, are contiguous along
// its contacts: the walk of metrics/percolation.h from its first fiber. A floc joined to its own
// image has no finite form; it comes out cut open where that walk did not cross, one copy of
// each fiber (the contacts across the cut are lost, and `spanned` says so). The copy is centred
// in a cube of side = its extent (segment ends and radius, along the widest axis) + 2 `margin`.
struct ExtractedFloc {
  State state;              // the floc's fibers only, in their stored order; strain 0, step 0
  double box_side = 0.0;    // [b]
  std::vector<int> fibers;  // their indices in the source state
  bool spanned = false;     // it was joined to its own image (cut open)
};
// `floc` is an id of find_flocs() (0 = the largest); `radius` b and half-length l of the
// segments [b]. Throws std::invalid_argument for an id with no floc.
ExtractedFloc extract_floc(const State& s, const LeesEdwardsBox& box,
                           const std::vector<Contact>& contacts, int floc, double half_length,
                           double radius, double margin);

}  // namespace flocsim
