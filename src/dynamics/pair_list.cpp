#include "dynamics/pair_list.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flocsim {

SkinPairList::SkinPairList(double cutoff, double skin) : cutoff_(cutoff), skin_(skin) {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff))
    throw std::invalid_argument("SkinPairList: cutoff must be positive and finite, got " +
                                std::to_string(cutoff));
  if (!(skin >= 0.0) || !std::isfinite(skin))
    throw std::invalid_argument("SkinPairList: skin must be >= 0 and finite, got " +
                                std::to_string(skin));
}

bool SkinPairList::still_complete(const LeesEdwardsBox& box,
                                  std::span<const Vec3> centres) const {
  if (!built_once_ || centres.size() != centres_at_build_.size() ||
      box.side != box_at_build_.side || box.shear_rate != box_at_build_.shear_rate)
    return false;
  // The strain since the build, from the offset (defined modulo one box in x): any value
  // congruent to it makes the bound of the header hold; the nearest is the true one while the
  // list lasts less than half a strain unit.
  double dgamma = (box.offset - box_at_build_.offset) / box.side;
  dgamma -= std::round(dgamma);
  const double R = cutoff_ + skin_;
  // Rounding of the separations (~1e-16 side) and of n below: a margin far above it.
  const double budget = skin_ - std::abs(dgamma) * R - 1e-9 * box.side;
  if (!(budget > 0.0)) return false;
  const double limit2 = 0.25 * budget * budget;  // every |n_i| < budget / 2
  // A fiber moved back into the box by a lattice vector (wrap_fibers) has the same pairs: n_i
  // is taken modulo the current lattice, any of whose vectors keeps the bound.
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Vec3& r0 = centres_at_build_[i];
    const Vec3 n = box.minimum_image(centres[i] - r0 - Vec3(dgamma * r0.z(), 0.0, 0.0));
    if (!(n.squaredNorm() < limit2)) return false;
  }
  return true;
}

void SkinPairList::rebuild(const LeesEdwardsBox& box, std::span<const Vec3> centres) {
  cells_.build(box, centres, cutoff_ + skin_);
  cells_.find_pairs(listed_);
  centres_at_build_.assign(centres.begin(), centres.end());
  box_at_build_ = box;
  built_once_ = true;
  ++rebuilds_;
}

void SkinPairList::find_pairs(const LeesEdwardsBox& box, std::span<const Vec3> centres,
                              std::vector<NeighbourPair>& pairs) {
  if (!still_complete(box, centres)) rebuild(box, centres);
  // The cell list's own test (CellList::add_if_within_cutoff), in the listed (i, j) order.
  pairs.clear();
  const double cutoff2 = cutoff_ * cutoff_;
  for (const NeighbourPair& listed : listed_) {
    const int i = listed.i, j = listed.j;
    int nz = 0;
    const Vec3 separation = box.minimum_image(centres[j] - centres[i], &nz);
    if (separation.squaredNorm() <= cutoff2) pairs.push_back({i, j, nz, separation});
  }
}

}  // namespace flocsim
