#include "dynamics/cell_list.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flocsim {
namespace {

// Three layers in z, three rows in y, and up to four columns in x (sheared layers).
constexpr int kMaxStencil = 3 * 3 * 4;

int wrap_index(int k, int n) {
  const int m = k % n;
  return m < 0 ? m + n : m;
}

int floor_div(int k, int n) { return (k - wrap_index(k, n)) / n; }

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
  cell_side_ = box.side / cells_per_side_;
  const int n = cells_per_side_;
  const int cells = n * n * n;

  centres_.assign(centres.begin(), centres.end());
  wrapped_.resize(count);
  cell_of_.resize(count);
  for (int i = 0; i < count; ++i) {
    const Vec3 wrapped = centres_[i] + box.wrap_shift(centres_[i]);
    wrapped_[i] = wrapped;
    cell_of_[i] = cell_index(clamped_cell(wrapped.x(), cell_side_, n),
                             clamped_cell(wrapped.y(), cell_side_, n),
                             clamped_cell(wrapped.z(), cell_side_, n));
  }

  // Counting sort by cell; visiting segments in index order keeps each cell ascending.
  cell_start_.assign(cells + 1, 0);
  for (int i = 0; i < count; ++i) ++cell_start_[cell_of_[i] + 1];
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_segments_.resize(count);
  cell_wrapped_.resize(count);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < count; ++i) {
    const int slot = cell_fill_[cell_of_[i]]++;
    cell_segments_[slot] = i;
    cell_wrapped_[slot] = wrapped_[i];
  }
}

int CellList::stencil(int cx, int cy, int cz, StencilEntry* entries) const {
  const int n = cells_per_side_;
  const double side = box_.side;
  int written = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    int tz = cz + dz;
    int images_up = 0;  // which z image of the box the neighbouring layer belongs to
    if (tz >= n) {
      tz -= n;
      images_up = 1;
    } else if (tz < 0) {
      tz += n;
      images_up = -1;
    }
    // A neighbour j in the image `images_up` sits at x_j + images_up * offset, so its own x
    // lies within the cutoff of x_i - images_up * offset: three columns unshifted, four when
    // shifted (a start at floor(cx - 1 - shift) covers [x_i - shift - w, x_i - shift + w]).
    int x_first = cx - 1;
    int x_columns = 3;
    if (images_up != 0) {
      const double shift = images_up * box_.offset / cell_side_;  // [cells]
      x_first = static_cast<int>(std::floor(cx - 1 - shift));
      x_columns = 4;
    }
    for (int dy = -1; dy <= 1; ++dy) {
      const int ty = wrap_index(cy + dy, n);
      const int my = floor_div(cy + dy, n);
      for (int k = 0; k < x_columns; ++k) {
        const int tx = wrap_index(x_first + k, n);
        const int mx = floor_div(x_first + k, n);
        entries[written++] = {cell_index(tx, ty, tz),
                              Vec3(mx * side + images_up * box_.offset, my * side, images_up * side)};
      }
    }
  }
  // With n >= 4 the columns, rows and layers above are all distinct; below that they wrap
  // onto each other, a cell would be visited twice, and one cell stands for several images.
  if (n < 4) {
    std::sort(entries, entries + written,
              [](const StencilEntry& a, const StencilEntry& b) { return a.cell < b.cell; });
    written = static_cast<int>(
        std::unique(entries, entries + written,
                    [](const StencilEntry& a, const StencilEntry& b) { return a.cell == b.cell; }) -
        entries);
  }
  return written;
}

void CellList::find_pairs(std::vector<NeighbourPair>& pairs) const {
  pairs.clear();
  const int n = cells_per_side_;
  const double cutoff2 = cutoff_ * cutoff_;
  // With n >= 4 each stencil cell is one definite image, and wrapped_j + image_shift - wrapped_i
  // is that image's separation up to rounding (~1e-16 side): a cheap test that rejects most
  // candidates before the minimum image. Its margin of 1e-9 side keeps every pair the minimum
  // image accepts. (Within the cutoff < side / 2 there is only one image.)
  const bool prefilter = n >= 4;
  const double reject = cutoff_ + 1e-9 * box_.side;
  const double reject2 = reject * reject;
  std::array<StencilEntry, kMaxStencil> entries;
  const int count = static_cast<int>(centres_.size());
  for (int i = 0; i < count; ++i) {
    const int c = cell_of_[i];
    const int stencil_size = stencil(c % n, (c / n) % n, c / (n * n), entries.data());
    const Vec3& ri = centres_[i];
    const Vec3& wrapped_i = wrapped_[i];
    const std::size_t first_of_i = pairs.size();
    for (int k = 0; k < stencil_size; ++k) {
      const StencilEntry& entry = entries[k];
      const Vec3 offset_i = entry.image_shift - wrapped_i;
      const int begin = cell_start_[entry.cell], end = cell_start_[entry.cell + 1];
      for (int slot = begin; slot < end; ++slot) {
        const int j = cell_segments_[slot];
        if (j <= i) continue;
        if (prefilter && (cell_wrapped_[slot] + offset_i).squaredNorm() > reject2) continue;
        int nz = 0;
        const Vec3 separation = box_.minimum_image(centres_[j] - ri, &nz);
        if (separation.squaredNorm() <= cutoff2) pairs.push_back({i, j, nz, separation});
      }
    }
    std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(first_of_i), pairs.end(),
              [](const NeighbourPair& a, const NeighbourPair& b) { return a.j < b.j; });
  }
}

}  // namespace flocsim
