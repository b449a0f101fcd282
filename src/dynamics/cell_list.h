// Neighbour search on segment centres in the Lees–Edwards box (DESIGN §4.8).
//
// The box is cut into n^3 cubic cells of side w = side / n >= cutoff, so a pair within the
// cutoff lies in the same or adjacent cells. Each pair of adjacent cells is visited once, from
// the lower one (a half stencil: +x; +y with x -1..1; the layer above with y -1..1). Across the
// top z face the layer above is the bottom layer of the sheared image, shifted by +offset in
// x, so its x indices start at floor(cx - 1 - offset / w) and span four cells, not three,
// because the shift is not a whole number of cells.
//
// With fewer than four cells per side the stencil would wrap onto itself (a cell reached twice,
// or standing for two images). There the 27 cells around a cell are already all the cells, so
// such boxes use one cell, i.e. all pairs, at no extra cost.
//
// build() and find_pairs() cost O(N): the number of cells is capped at about one per segment,
// each segment meets the ~14 half-stencil cells around it, and the pairs are put in (i, j) order
// by a counting sort.
#pragma once

#include <span>
#include <vector>

#include "dynamics/box.h"
#include "model/state.h"

namespace flocsim {

struct NeighbourPair {
  int i = 0;  // segment index, i < j
  int j = 0;  // segment index
  // Minimum image of r_j - r_i [b], exactly as box.minimum_image computes it:
  //   separation = r_j - r_i - nz (offset, 0, side) - (mx side, my side, 0) for integers mx, my,
  // so the image of j moves at v_j + box.image_velocity(nz) relative to the lab.
  int nz = 0;
  Vec3 separation = Vec3::Zero();
};

class CellList {
 public:
  // Bins the centres [b] into cells of side >= cutoff [b] (cutoff > 0). Centres may lie outside
  // [0, side)^3 (fibers are kept whole); they are wrapped into the box for binning only. The
  // centres are copied: the list does not refer to the caller's array afterwards. Buffers keep
  // their capacity from one build to the next.
  void build(const LeesEdwardsBox& box, std::span<const Vec3> centres, double cutoff);

  // Replaces the contents of `pairs` with every pair i < j whose minimum-image separation d
  // has d.squaredNorm() <= cutoff^2, each once, sorted by (i, j). When cutoff >= side / 2 a
  // pair may be within the cutoff through several images; only the minimum image is reported.
  void find_pairs(std::vector<NeighbourPair>& pairs);

  int cells_per_side() const { return cells_per_side_; }
  double cell_side() const { return cell_side_; }  // [b]

 private:
  // A cell of the half stencil, and the lattice vector that takes a wrapped position in it to
  // the image next to the stencil's centre cell [b].
  struct StencilEntry {
    int cell;
    Vec3 image_shift;
  };
  static constexpr int kMaxStencil = 1 + 3 + 3 * 4;

  // Half stencil of cell (cx, cy, cz), without the cell itself; needs n >= 4. Returns the
  // count written to `entries`.
  int half_stencil(int cx, int cy, int cz, StencilEntry* entries) const;
  // Appends the pair (p, q) (either order) to unsorted_pairs_ if within the cutoff.
  void add_if_within_cutoff(int p, int q);
  void find_all_pairs(std::vector<NeighbourPair>& pairs) const;
  int cell_index(int cx, int cy, int cz) const {
    return (cz * cells_per_side_ + cy) * cells_per_side_ + cx;
  }

  LeesEdwardsBox box_;
  double cutoff_ = 0.0;  // [b]
  int cells_per_side_ = 0;
  double cell_side_ = 0.0;     // [b]
  std::vector<Vec3> centres_;  // copy of the centres as given [b]
  std::vector<Vec3> wrapped_;  // the centres wrapped into [0, side)^3 [b]
  std::vector<int> cell_of_;   // cell of each segment
  std::vector<int>
      cell_start_;  // (n^3 + 1): segments of cell c are [cell_start_[c], cell_start_[c+1])
  std::vector<int> cell_fill_;      // (n^3): next free slot of each cell during the sort
  std::vector<int> cell_segments_;  // segment indices grouped by cell
  std::vector<Vec3> cell_wrapped_;  // wrapped centres in the order of cell_segments_ [b]
  // Images of the segments in one cell's half stencil, as flat arrays [b].
  std::vector<double> candidate_x_, candidate_y_, candidate_z_, candidate_distance2_;
  std::vector<int> candidate_segment_;
  std::vector<NeighbourPair> unsorted_pairs_;  // pairs in cell order, before the (i, j) sort
  std::vector<int> pair_start_;                // (N + 1): counting sort of the pairs by i
};

}  // namespace flocsim
