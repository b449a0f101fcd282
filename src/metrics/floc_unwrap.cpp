#include "metrics/floc_unwrap.h"

#include <cmath>
#include <limits>
#include <string>

#include "dynamics/neighbor_search.h"
#include "metrics/percolation.h"

namespace flocsim {

namespace {

// The Lees–Edwards lattice vector (mx L + nz delta, my L, nz L) nearest to v, exact, and its
// integers in n.
Vec3 nearest_lattice_vector(const LeesEdwardsBox& box, const Vec3& v, std::array<int, 3>& n) {
  const double L = box.side;
  const double nz = std::round(v.z() / L), my = std::round(v.y() / L);
  const double mx = std::round((v.x() - nz * box.offset) / L);
  n = {static_cast<int>(mx), static_cast<int>(my), static_cast<int>(nz)};
  return Vec3(mx * L + nz * box.offset, my * L, nz * L);
}

}  // namespace

FlocUnwrap unwrap_flocs(const State& s, const LeesEdwardsBox& box,
                        const std::vector<Contact>& contacts) {
  const int nf = s.fibers();
  const FlocPercolation percolation = floc_percolation(s, box, contacts);
  FlocUnwrap out;
  out.floc_of_fiber = percolation.floc_of_fiber;
  out.spans = percolation.spans;
  out.shift.assign(static_cast<std::size_t>(nf), Vec3::Zero());
  out.image.assign(static_cast<std::size_t>(nf), {0, 0, 0});

  std::vector<Vec3> com(static_cast<std::size_t>(nf), Vec3::Zero());
  for (int f = 0; f < nf; ++f) com[static_cast<std::size_t>(f)] = fiber_center(s, f);
  const auto lattice = [&](const Vec3& v, std::array<int, 3>& n) {
    return nearest_lattice_vector(box, v, n);
  };
  // The percolation walk has carried every fiber's centre along its floc's contacts.
  std::vector<std::vector<int>> members_of(percolation.sizes.size());
  for (int f = 0; f < nf; ++f)
    if (const int floc = out.floc_of_fiber[static_cast<std::size_t>(f)]; floc >= 0)
      members_of[static_cast<std::size_t>(floc)].push_back(f);
  std::vector<Vec3> unwrapped = percolation.unwrapped;
  for (int floc = 0; floc < static_cast<int>(members_of.size()); ++floc) {
    if (out.floc_spans(floc)) continue;
    const std::vector<int>& members = members_of[static_cast<std::size_t>(floc)];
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

ExtractedFloc extract_floc(const State& s, const LeesEdwardsBox& box,
                           const std::vector<Contact>& contacts, int floc, double half_length,
                           double radius, double margin) {
  const FlocPercolation percolation = floc_percolation(s, box, contacts);
  if (floc < 0 || floc >= static_cast<int>(percolation.sizes.size()))
    throw std::invalid_argument("no floc " + std::to_string(floc) + " (the frame has " +
                                std::to_string(percolation.sizes.size()) + ")");
  ExtractedFloc out;
  const auto& spans = percolation.spans[static_cast<std::size_t>(floc)];
  out.spanned = spans[0] || spans[1] || spans[2];
  std::vector<int> lengths;
  for (int f = 0; f < s.fibers(); ++f) {
    if (percolation.floc_of_fiber[static_cast<std::size_t>(f)] != floc) continue;
    out.fibers.push_back(f);
    lengths.push_back(s.segments_of(f));
    // The walk's centre minus the stored one, rounded to its lattice vector so that every
    // segment moves by the same exact vector.
    std::array<int, 3> image{};
    const Vec3 shift = nearest_lattice_vector(
        box, percolation.unwrapped[static_cast<std::size_t>(f)] - fiber_center(s, f), image);
    for (int i = s.first_segment(f); i < s.end_segment(f); ++i) {
      out.state.r.push_back(s.r[static_cast<std::size_t>(i)] + shift);
      out.state.q.push_back(s.q[static_cast<std::size_t>(i)]);
    }
  }
  out.state.set_fiber_lengths(lengths);
  Vec3 low = Vec3::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (int i = 0; i < out.state.segments(); ++i) {
    const Vec3 half = half_length * axis(out.state.q[static_cast<std::size_t>(i)]);
    const Vec3& centre = out.state.r[static_cast<std::size_t>(i)];
    for (const Vec3& end : {Vec3(centre - half), Vec3(centre + half)}) {
      low = low.cwiseMin(end - Vec3::Constant(radius));
      high = high.cwiseMax(end + Vec3::Constant(radius));
    }
  }
  out.box_side = (high - low).maxCoeff() + 2.0 * margin;
  const Vec3 to_centre = Vec3::Constant(0.5 * out.box_side) - 0.5 * (low + high);
  for (Vec3& r : out.state.r) r += to_centre;
  return out;
}

FlocUnwrap unwrap_flocs(const Params& P, const State& s, const LeesEdwardsBox& box) {
  NeighborSearch search(P, 1);
  std::vector<Contact> contacts;
  search.find(s, box, contacts);
  return unwrap_flocs(s, box, contacts);
}

}  // namespace flocsim
