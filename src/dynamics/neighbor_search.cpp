#include "dynamics/neighbor_search.h"

#include <algorithm>

#include "dynamics/segment_distance.h"

namespace flocsim {

NeighborSearch::NeighborSearch(const Params& P, int threads)
    : P_(P),
      own_pool_(std::make_unique<WorkerPool>(threads)),
      pool_(own_pool_.get()),
      cutoff_(2.0 * P.l + 2.0 + P.h_c),
      pairs_list_(cutoff_, kSkinOfCutoff * cutoff_) {}

NeighborSearch::NeighborSearch(const Params& P, WorkerPool& pool)
    : P_(P),
      pool_(&pool),
      cutoff_(2.0 * P.l + 2.0 + P.h_c),
      pairs_list_(cutoff_, kSkinOfCutoff * cutoff_) {}

NeighborSearch::~NeighborSearch() = default;

void NeighborSearch::find(const State& s, const LeesEdwardsBox& box,
                          std::vector<Contact>& contacts) {
  contacts.clear();
  const int n = s.segments();
  axes_.resize(n);
  for (int i = 0; i < n; ++i) axes_[i] = axis(s.q[i]);
  if (2.0 * cutoff_ < box.side)
    pairs_list_.find_pairs(box, s.r, pairs_);
  else
    find_all_images(box, s.r);
  // Candidates are tested in parallel into their own slots, then kept in pair order: the
  // contact list does not depend on the thread count.
  const int np = static_cast<int>(pairs_.size());
  candidate_.resize(np);
  pool_->for_each(np, 256, [&](int k, int) {
    const NeighbourPair& pair = pairs_[k];
    Contact& c = candidate_[k];
    c.seg_a = -1;
    const int a = pair.i, b = pair.j;
    if (s.fiber_of(a) == s.fiber_of(b) && b - a < 2) return;  // joined neighbours
    // Cheap lower bounds on the axes' distance first: every point of b's axis lies within l of
    // its centre, and a distance to a line changes by at most a point's move, so the distance
    // exceeds that of b's centre from a's line less l (and the same from b's line). A pair beyond
    // 2 + h_c by a margin far above rounding cannot be in contact; the exact test decides the rest.
    const Vec3& d = pair.separation;
    const double reach = P_.l + 2.0 + P_.h_c + 1e-9 * cutoff_;
    const double reach2 = reach * reach;
    const double along_a = d.dot(axes_[a]), along_b = d.dot(axes_[b]), d2 = d.squaredNorm();
    if (d2 - along_a * along_a > reach2 || d2 - along_b * along_b > reach2) return;
    const Vec3 rb = s.r[a] + pair.separation;  // image of b next to a
    const auto geom = spherocylinder_contact(s.r[a], axes_[a], P_.l, rb, axes_[b], P_.l);
    if (!(geom.gap < P_.h_c)) return;
    c.seg_a = a;
    c.seg_b = b;
    c.nz = pair.nz;
    c.h = geom.gap;
    c.n = geom.normal;
    c.G_a = geom.contact_point - s.r[a];
    c.G_b = geom.contact_point - rb;
  });
  for (const Contact& c : candidate_)
    if (c.seg_a >= 0) contacts.push_back(c);
}

void NeighborSearch::find_all_images(const LeesEdwardsBox& box, std::span<const Vec3> centres) {
  // A pair may be within the cutoff at several images, each a contact of its own (a one-segment
  // fiber of length L in a box of 1.5 L meets another at up to two images along each axis), and
  // the minimum image as box.minimum_image rounds it (z first) need not be the nearest once
  // separations reach half the box. So every pair's images within the cutoff are taken around
  // it: O(N^2), as the cell list is in a box this small (one cell).
  pairs_.clear();
  const int count = static_cast<int>(centres.size());
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      int nz = 0;
      const Vec3 d = box.minimum_image(centres[j] - centres[i], &nz);
      box.for_each_image(d, nz, cutoff_, [&](const Vec3& image, int image_nz) {
        pairs_.push_back({i, j, image_nz, image});
      });
    }
  }
}

}  // namespace flocsim
