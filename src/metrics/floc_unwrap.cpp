#include "metrics/floc_unwrap.h"

#include <cmath>
#include <queue>

#include "dynamics/neighbor_search.h"
#include "metrics/percolation.h"

namespace flocsim {

FlocUnwrap unwrap_flocs(const State& s, const LeesEdwardsBox& box,
                        const std::vector<Contact>& contacts) {
  const int nf = s.fibers(), nseg = s.segments_per_fiber;
  const FlocPercolation percolation = floc_percolation(s, box, contacts);
  FlocUnwrap out;
  out.floc_of_fiber = percolation.floc_of_fiber;
  out.spans = percolation.spans;
  out.shift.assign(static_cast<std::size_t>(nf), Vec3::Zero());
  out.image.assign(static_cast<std::size_t>(nf), {0, 0, 0});

  std::vector<Vec3> com(static_cast<std::size_t>(nf), Vec3::Zero());
  for (int f = 0; f < nf; ++f) com[static_cast<std::size_t>(f)] = fiber_center(s, f);
  struct Edge {
    int to;
    Vec3 shift;  // unwrapped centre of `to` minus that of the fiber the edge leaves
  };
  std::vector<std::vector<Edge>> edges(static_cast<std::size_t>(nf));
  for (const Contact& c : contacts) {
    const int fa = c.seg_a / nseg, fb = c.seg_b / nseg;
    if (fa == fb) continue;
    const auto ua = static_cast<std::size_t>(fa), ub = static_cast<std::size_t>(fb);
    const Vec3 d = box.minimum_image(s.r[static_cast<std::size_t>(c.seg_b)] -
                                     s.r[static_cast<std::size_t>(c.seg_a)]);
    const Vec3 shift = (s.r[static_cast<std::size_t>(c.seg_a)] - com[ua]) + d -
                       (s.r[static_cast<std::size_t>(c.seg_b)] - com[ub]);
    edges[ua].push_back({fb, shift});
    edges[ub].push_back({fa, -shift});
  }

  const double L = box.side;
  // Integers of the lattice vector nearest to v, and the exact vector.
  auto lattice = [&](const Vec3& v, std::array<int, 3>& n) {
    const double nz = std::round(v.z() / L), my = std::round(v.y() / L);
    const double mx = std::round((v.x() - nz * box.offset) / L);
    n = {static_cast<int>(mx), static_cast<int>(my), static_cast<int>(nz)};
    return Vec3(mx * L + nz * box.offset, my * L, nz * L);
  };
  std::vector<char> seen(static_cast<std::size_t>(nf), 0);
  std::vector<Vec3> unwrapped(static_cast<std::size_t>(nf));
  for (int start = 0; start < nf; ++start) {
    const int floc = out.floc_of_fiber[static_cast<std::size_t>(start)];
    if (floc < 0 || seen[static_cast<std::size_t>(start)] || out.floc_spans(floc)) continue;
    std::vector<int> members;
    std::queue<int> queue;
    queue.push(start);
    seen[static_cast<std::size_t>(start)] = 1;
    unwrapped[static_cast<std::size_t>(start)] = com[static_cast<std::size_t>(start)];
    while (!queue.empty()) {
      const int a = queue.front();
      queue.pop();
      members.push_back(a);
      for (const Edge& e : edges[static_cast<std::size_t>(a)]) {
        const auto u = static_cast<std::size_t>(e.to);
        if (seen[u]) continue;
        seen[u] = 1;
        unwrapped[u] = unwrapped[static_cast<std::size_t>(a)] + e.shift;
        queue.push(e.to);
      }
    }
    Vec3 centroid = Vec3::Zero();
    for (int f : members) {
      const auto u = static_cast<std::size_t>(f);
      std::array<int, 3> n{};
      unwrapped[u] = com[u] + lattice(unwrapped[u] - com[u], n);
      centroid += unwrapped[u] / static_cast<double>(members.size());
    }
    // One more lattice vector for the whole floc: its centroid into [0, L)^3.
    const Vec3 into_box = box.wrap_shift(centroid);
    for (int f : members) {
      const auto u = static_cast<std::size_t>(f);
      out.shift[u] = lattice(unwrapped[u] + into_box - com[u], out.image[u]);
    }
  }
  return out;
}

FlocUnwrap unwrap_flocs(const Params& P, const State& s, const LeesEdwardsBox& box) {
  NeighborSearch search(P, 1);
  std::vector<Contact> contacts;
  search.find(s, box, contacts);
  return unwrap_flocs(s, box, contacts);
}

}  // namespace flocsim
