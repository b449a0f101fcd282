// Candidate pairs within a cutoff, kept from step to step with a skin (a Verlet list in the
// sheared frame; DESIGN §4.8).
//
// A rebuild lists, with the cell list, every pair within R = cutoff + skin. Later calls only
// recompute each listed pair's minimum image and keep those within the cutoff, which is exactly
// what the cell list reports at that cutoff (the same box.minimum_image on the same centres), as
// long as no unlisted pair can have come within it. That holds while
//
//     2 max_i |n_i| + |dgamma| R < skin,
//
// n_i = r_i - r_i(build) - dgamma z_i(build) e_x the displacement of segment i beyond the affine
// shear (modulo the lattice of the current box), dgamma the strain since the build (taken from the change of the Lees–Edwards offset, so
// the images across the sheared z faces are counted in the affine part). Proof: a separation of
// any image of a pair at build s0 becomes s0 + dgamma s0_z e_x + (n_j - n_i) plus a lattice
// vector along x, so its length exceeds |s0| (1 - |dgamma|) - 2 max |n|; a pair now within the
// cutoff had every image beyond R at build only if the inequality fails. Each call checks it and
// rebuilds when it fails, so the pairs (and everything computed from them) are identical to a
// cell-list search every step, whatever the skin: the skin only sets how often the list is
// rebuilt.
//
// In shear the affine term sets the rebuild interval: a list lasts a strain of about
// skin / R, fewer steps when fibers rotate fast relative to the flow.
#pragma once

#include <span>
#include <vector>

#include "dynamics/box.h"
#include "dynamics/cell_list.h"
#include "model/state.h"

namespace flocsim {

class SkinPairList {
 public:
  // cutoff, skin [b]; cutoff > 0, skin >= 0 (0: a rebuild every call).
  SkinPairList(double cutoff, double skin);

  // Replaces `pairs` with every pair i < j of `centres` whose minimum-image separation d has
  // d.squaredNorm() <= cutoff^2, sorted by (i, j): the same pairs, in the same order, with the
  // same nz and separation bit for bit, as CellList::find_pairs at `cutoff`.
  void find_pairs(const LeesEdwardsBox& box, std::span<const Vec3> centres,
                  std::vector<NeighbourPair>& pairs);

  double cutoff() const { return cutoff_; }
  double skin() const { return skin_; }
  long rebuilds() const { return rebuilds_; }  // since construction

 private:
  // Whether the pairs listed at the last rebuild still contain every pair within the cutoff.
  bool still_complete(const LeesEdwardsBox& box, std::span<const Vec3> centres) const;
  void rebuild(const LeesEdwardsBox& box, std::span<const Vec3> centres);

  double cutoff_, skin_;
  CellList cells_;
  std::vector<NeighbourPair> listed_;             // the cell list's pairs within R at the build
  std::vector<Vec3> centres_at_build_;            // [b]
  LeesEdwardsBox box_at_build_;
  bool built_once_ = false;
  long rebuilds_ = 0;
};

}  // namespace flocsim
