#include "dynamics/cell_list.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flocsim {
namespace {

int wrap_index(int k, int n) {
  const int m = k % n;
  return m < 0 ? m + n : m;
}

int floor_div(int k, int n) {
  return (k - wrap_index(k, n)) / n;
}

int clamped_cell(double coordinate, double cell_side, int n) {
  // A wrapped coordinate can round up to exactly `side`; it belongs to the last cell.
  const int k = static_cast<int>(std::floor(coordinate / cell_side));
  return std::clamp(k, 0, n - 1);
}

}  // namespace

void CellList::build(const LeesEdwardsBox& box, std::span<const Vec3> centres, double cutoff) {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff)) {
    throw std::invalid_argument("CellList: cutoff must be positive and finite, got " +
                                std::to_string(cutoff));
  }
  if (!(box.side > 0.0) || !std::isfinite(box.side)) {
    throw std::invalid_argument("CellList: box side must be positive and finite, got " +
                                std::to_string(box.side));
  }
  box_ = box;
  cutoff_ = cutoff;
  const int count = static_cast<int>(centres.size());

  // Cells no smaller than the cutoff, with a relative margin of 1e-10 so that rounding in the
  // wrapped coordinates (~1e-16 side) can never move a pair at the cutoff two cells apart.
  // At most about one cell per segment keeps memory and the cell sweep O(N).
  const double fit = std::floor(box.side / cutoff * (1.0 - 1e-10));
  const int memory_cap = static_cast<int>(std::cbrt(static_cast<double>(count))) + 1;
  cells_per_side_ = std::clamp(static_cast<int>(std::min(fit, 1e6)), 1, memory_cap);
  if (cells_per_side_ < 4) cells_per_side_ = 1;
  cell_side_ = box.side / cells_per_side_;
  const int n = cells_per_side_;
  const int cells = n * n * n;

  centres_.assign(centres.begin(), centres.end());
  cell_of_.resize(count);
  cell_start_.assign(cells + 1, 0);
  cell_segments_.resize(count);
  cell_wrapped_.resize(count);
  if (n == 1) return;  // find_all_pairs needs no cells

  // Counting sort by cell.
  wrapped_.resize(count);
  for (int i = 0; i < count; ++i) {
    wrapped_[i] = centres_[i] + box.wrap_shift(centres_[i]);
    cell_of_[i] = cell_index(clamped_cell(wrapped_[i].x(), cell_side_, n),
                             clamped_cell(wrapped_[i].y(), cell_side_, n),
                             clamped_cell(wrapped_[i].z(), cell_side_, n));
    ++cell_start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < count; ++i) {
    const int slot = cell_fill_[cell_of_[i]]++;
    cell_segments_[slot] = i;
    cell_wrapped_[slot] = wrapped_[i];
  }
}

int CellList::half_stencil(int cx, int cy, int cz, StencilEntry* entries) const {
  const int n = cells_per_side_;
  const double side = box_.side;
  int written = 0;
  const auto add = [&](int x, int y, int z, int images_up) {
    entries[written++] = {cell_index(wrap_index(x, n), wrap_index(y, n), z),
                          Vec3(floor_div(x, n) * side + images_up * box_.offset,
                               floor_div(y, n) * side, images_up * side)};
  };
  add(cx + 1, cy, cz, 0);
  for (int dx = -1; dx <= 1; ++dx) add(cx + dx, cy + 1, cz, 0);
  if (cz + 1 < n) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) add(cx + dx, cy + dy, cz + 1, 0);
    }
  } else {
    // The layer above is the bottom layer of the z+ image, displaced by +offset in x: a
    // neighbour j there sits at x_j + offset, so its own x is within the cutoff of
    // x_i - offset, which four columns from floor(cx - 1 - offset / w) cover.
    const int x_first = static_cast<int>(std::floor(cx - 1 - box_.offset / cell_side_));
    for (int dy = -1; dy <= 1; ++dy) {
      for (int k = 0; k < 4; ++k) add(x_first + k, cy + dy, 0, 1);
    }
  }
  return written;
}

void CellList::add_if_within_cutoff(int p, int q) {
  const int i = std::min(p, q), j = std::max(p, q);
  int nz = 0;
  const Vec3 separation = box_.minimum_image(centres_[j] - centres_[i], &nz);
  if (separation.squaredNorm() <= cutoff_ * cutoff_)
    unsorted_pairs_.push_back({i, j, nz, separation});
}

void CellList::find_all_pairs(std::vector<NeighbourPair>& pairs) const {
  const int count = static_cast<int>(centres_.size());
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      int nz = 0;
      const Vec3 separation = box_.minimum_image(centres_[j] - centres_[i], &nz);
      if (separation.squaredNorm() <= cutoff_ * cutoff_) pairs.push_back({i, j, nz, separation});
    }
  }
}

void CellList::find_pairs(std::vector<NeighbourPair>& pairs) {
  pairs.clear();
  const int n = cells_per_side_;
  if (n == 1) {
    find_all_pairs(pairs);
    return;
  }

  // Each stencil cell is one definite image, and wrapped_q + image_shift - wrapped_p is that
  // image's separation up to rounding (~1e-16 side): a cheap test that rejects most candidates
  // before the minimum image. Its margin of 1e-9 side keeps every pair the minimum image would
  // accept; the cutoff (<= side / 4) leaves room for only one image within it.
  const double reject = cutoff_ + 1e-9 * box_.side;
  const double reject2 = reject * reject;
  unsorted_pairs_.clear();
  std::array<StencilEntry, kMaxStencil> entries;
  for (int cz = 0; cz < n; ++cz) {
    for (int cy = 0; cy < n; ++cy) {
      for (int cx = 0; cx < n; ++cx) {
        const int c = cell_index(cx, cy, cz);
        const int begin = cell_start_[c], end = cell_start_[c + 1];
        if (begin == end) continue;

        // Gather the images of the half stencil's segments once per cell into flat arrays, so
        // that each segment of the cell runs one long, vectorisable distance loop over them
        // instead of many loops over cells of two or three.
        candidate_x_.clear();
        candidate_y_.clear();
        candidate_z_.clear();
        candidate_segment_.clear();
        const int stencil_size = half_stencil(cx, cy, cz, entries.data());
        for (int k = 0; k < stencil_size; ++k) {
          const Vec3& shift = entries[k].image_shift;
          for (int b = cell_start_[entries[k].cell]; b < cell_start_[entries[k].cell + 1]; ++b) {
            candidate_x_.push_back(cell_wrapped_[b].x() + shift.x());
            candidate_y_.push_back(cell_wrapped_[b].y() + shift.y());
            candidate_z_.push_back(cell_wrapped_[b].z() + shift.z());
            candidate_segment_.push_back(cell_segments_[b]);
          }
        }
        const int candidates = static_cast<int>(candidate_segment_.size());
        candidate_distance2_.resize(candidates);

        for (int a = begin; a < end; ++a) {
          const Vec3& wa = cell_wrapped_[a];
          for (int b = a + 1; b < end; ++b) {
            if ((cell_wrapped_[b] - wa).squaredNorm() <= reject2) {
              add_if_within_cutoff(cell_segments_[a], cell_segments_[b]);
            }
          }
          const double xa = wa.x(), ya = wa.y(), za = wa.z();
          for (int k = 0; k < candidates; ++k) {
            const double dx = candidate_x_[k] - xa, dy = candidate_y_[k] - ya,
                         dz = candidate_z_[k] - za;
            candidate_distance2_[k] = dx * dx + dy * dy + dz * dz;
          }
          for (int k = 0; k < candidates; ++k) {
            if (candidate_distance2_[k] <= reject2) {
              add_if_within_cutoff(cell_segments_[a], candidate_segment_[k]);
            }
          }
        }
      }
    }
  }

  // Counting sort by i, then each i's few pairs by j.
  const int count = static_cast<int>(centres_.size());
  pair_start_.assign(count + 1, 0);
  for (const NeighbourPair& p : unsorted_pairs_) ++pair_start_[p.i + 1];
  for (int i = 0; i < count; ++i) pair_start_[i + 1] += pair_start_[i];
  pairs.resize(unsorted_pairs_.size());
  for (const NeighbourPair& p : unsorted_pairs_) pairs[pair_start_[p.i]++] = p;
  // pair_start_[i] now marks the end of i's block, which begins where i - 1's ends.
  int block_begin = 0;
  for (int i = 0; i < count; ++i) {
    if (pair_start_[i] - block_begin > 1) {
      std::sort(pairs.begin() + block_begin, pairs.begin() + pair_start_[i],
                [](const NeighbourPair& x, const NeighbourPair& y) { return x.j < y.j; });
    }
    block_begin = pair_start_[i];
  }
}

}  // namespace flocsim
