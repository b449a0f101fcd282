#include "dynamics/neighbor_search.h"

#include "dynamics/segment_distance.h"

namespace flocsim {

NeighborSearch::NeighborSearch(const Params& P) : P_(P), cutoff_(2.0 * P.l + 2.0 + P.h_c) {}

void NeighborSearch::find(const State& s, const LeesEdwardsBox& box,
                          std::vector<Contact>& contacts) {
  contacts.clear();
  const int n = s.segments();
  axes_.resize(n);
  for (int i = 0; i < n; ++i) axes_[i] = axis(s.q[i]);
  cells_.build(box, s.r, cutoff_);
  cells_.find_pairs(pairs_);
  for (const NeighbourPair& pair : pairs_) {
    const int a = pair.i, b = pair.j;
    if (s.fiber_of(a) == s.fiber_of(b) && b - a < 2) continue;  // joined neighbours
    const Vec3 rb = s.r[a] + pair.separation;                   // image of b next to a
    const auto k = spherocylinder_contact(s.r[a], axes_[a], P_.l, rb, axes_[b], P_.l);
    if (!(k.gap < P_.h_c)) continue;
    Contact c;
    c.seg_a = a;
    c.seg_b = b;
    c.nz = pair.nz;
    c.h = k.gap;
    c.n = k.normal;
    c.G_a = k.contact_point - s.r[a];
    c.G_b = k.contact_point - rb;
    contacts.push_back(c);
  }
}

}  // namespace flocsim
