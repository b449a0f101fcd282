#include "metrics/percolation.h"

#include <cmath>
#include <queue>

#include "dynamics/neighbor_search.h"
#include "metrics/contact_graph.h"

namespace flocsim {

FlocPercolation floc_percolation(const State& s, const LeesEdwardsBox& box,
                                 const std::vector<Contact>& contacts) {
  const int nf = s.fibers();
  std::vector<FiberPair> pairs;
  for (const Contact& c : contacts)
    if (s.fiber_of(c.seg_a) != s.fiber_of(c.seg_b))
      pairs.push_back({s.fiber_of(c.seg_a), s.fiber_of(c.seg_b)});
  const Flocs flocs = find_flocs(nf, pairs);

  std::vector<Vec3> com(nf, Vec3::Zero());
  for (int i = 0; i < s.segments(); ++i) {
    const int f = s.fiber_of(i);
    com[f] += s.r[i] / s.segments_of(f);
  }
  // Edges: b's unwrapped centre = a's + (segment a -> its centre offset) + contact vector.
  struct Edge {
    int to;
    Vec3 shift;
  };
  std::vector<std::vector<Edge>> edges(nf);
  for (const Contact& c : contacts) {
    const int fa = s.fiber_of(c.seg_a), fb = s.fiber_of(c.seg_b);
    if (fa == fb) continue;
    // The contact's image of b: G_a - G_b up to rounding. That is the minimum image unless
    // segments reach half the box (NeighborSearch::find); the lattice vector between the two
    // is taken exactly, so a contact at the minimum image gives the minimum image to the bit.
    Vec3 d = box.minimum_image(s.r[c.seg_b] - s.r[c.seg_a]);
    const Vec3 t = (c.G_a - c.G_b) - d;
    const double kz = std::round(t.z() / box.side), ky = std::round(t.y() / box.side);
    const double kx = std::round((t.x() - kz * box.offset) / box.side);
    if (kx != 0.0 || ky != 0.0 || kz != 0.0)
      d += Vec3(kx * box.side + kz * box.offset, ky * box.side, kz * box.side);
    const Vec3 shift = (s.r[c.seg_a] - com[fa]) + d - (s.r[c.seg_b] - com[fb]);
    edges[fa].push_back({fb, shift});
    edges[fb].push_back({fa, -shift});
  }

  FlocPercolation out;
  out.floc_of_fiber = flocs.floc_of_fiber;
  out.sizes = flocs.sizes;
  out.spans.assign(flocs.sizes.size(), {false, false, false});
  std::vector<Vec3>& unwrapped = out.unwrapped;
  unwrapped = com;
  std::vector<char> seen(nf, 0);
  const double side = box.side;
  for (int start = 0; start < nf; ++start) {
    const int floc = flocs.floc_of_fiber[start];
    if (floc < 0 || seen[start]) continue;
    std::queue<int> queue;
    queue.push(start);
    seen[start] = 1;
    unwrapped[start] = com[start];
    while (!queue.empty()) {
      const int a = queue.front();
      queue.pop();
      for (const Edge& e : edges[a]) {
        const Vec3 x = unwrapped[a] + e.shift;
        if (!seen[e.to]) {
          seen[e.to] = 1;
          unwrapped[e.to] = x;
          queue.push(e.to);
          continue;
        }
        // A second path to the same fiber: the two positions differ by a lattice vector
        // (nz delta + mx side, my side, nz side); zero unless the loop crosses the boundary.
        const Vec3 loop = x - unwrapped[e.to];
        const double nz = std::round(loop.z() / side);
        const double my = std::round(loop.y() / side);
        const double mx = std::round((loop.x() - nz * box.offset) / side);
        if (mx != 0.0) out.spans[floc][0] = true;
        if (my != 0.0) out.spans[floc][1] = true;
        if (nz != 0.0) out.spans[floc][2] = true;
      }
    }
  }
  return out;
}

FlocPercolation floc_percolation(const Params& P, const State& s, const LeesEdwardsBox& box) {
  NeighborSearch search(P, 1);
  std::vector<Contact> contacts;
  search.find(s, box, contacts);
  return floc_percolation(s, box, contacts);
}

}  // namespace flocsim
