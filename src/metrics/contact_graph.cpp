#include "metrics/contact_graph.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

namespace flocsim {

namespace {

// Union–find with union by size and path halving: near-constant time per operation.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(static_cast<std::size_t>(n)), size_(parent_.size(), 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }

  void unite(int x, int y) {
    x = find(x);
    y = find(y);
    if (x == y) return;
    if (size_[x] < size_[y]) std::swap(x, y);
    parent_[y] = x;
    size_[x] += size_[y];
  }

  int size(int x) { return size_[find(x)]; }

 private:
  std::vector<int> parent_, size_;
};

}  // namespace

SegmentFibers::SegmentFibers(int segments_per_fiber) : segments_per_fiber_(segments_per_fiber) {
  if (segments_per_fiber <= 0) {
    throw std::invalid_argument(
        fmt::format("contact graph: segments_per_fiber = {}; must be > 0", segments_per_fiber));
  }
}

SegmentFibers::SegmentFibers(const State& s)
    : segments_per_fiber_(s.segments_per_fiber), table_(s.segment_fiber) {}

int inter_fiber_contacts(std::span<const SegmentPair> contacts, const SegmentFibers& fiber_of) {
  return static_cast<int>(std::count_if(contacts.begin(), contacts.end(), [&](SegmentPair c) {
    return fiber_of(c.i) != fiber_of(c.j);
  }));
}

double contacts_per_fiber(std::span<const SegmentPair> contacts, const SegmentFibers& fiber_of,
                          int fibers) {
  if (fibers <= 0) {
    throw std::invalid_argument(fmt::format("contact graph: fibers = {}; must be > 0", fibers));
  }
  return 2.0 * inter_fiber_contacts(contacts, fiber_of) / fibers;
}

std::vector<FiberPair> fibers_in_contact(std::span<const SegmentPair> contacts,
                                         const SegmentFibers& fiber_of) {
  std::vector<FiberPair> pairs;
  pairs.reserve(contacts.size());
  for (const SegmentPair c : contacts) {
    const int a = fiber_of(c.i);
    const int b = fiber_of(c.j);
    if (a != b) pairs.push_back({std::min(a, b), std::max(a, b)});
  }
  const auto key = [](FiberPair p) { return std::pair(p.a, p.b); };
  std::sort(pairs.begin(), pairs.end(),
            [&](FiberPair x, FiberPair y) { return key(x) < key(y); });
  pairs.erase(std::unique(pairs.begin(), pairs.end(),
                          [&](FiberPair x, FiberPair y) { return key(x) == key(y); }),
              pairs.end());
  return pairs;
}

double Flocs::largest_share() const {
  if (sizes.empty() || fibers <= 0) return 0.0;
  return static_cast<double>(sizes.front()) / fibers;
}

Flocs find_flocs(int fibers, std::span<const FiberPair> contacts) {
  if (fibers < 0) {
    throw std::invalid_argument(fmt::format("contact graph: fibers = {}; must be >= 0", fibers));
  }
  DisjointSets sets(fibers);
  for (const FiberPair c : contacts) {
    if (c.a < 0 || c.a >= fibers || c.b < 0 || c.b >= fibers) {
      throw std::out_of_range(fmt::format(
          "contact graph: fiber pair ({}, {}) outside [0, {})", c.a, c.b, fibers));
    }
    sets.unite(c.a, c.b);
  }

  // Visiting fibers in index order meets each component first at its smallest fiber index.
  struct Component {
    int root, size, first_fiber;
  };
  std::vector<Component> components;
  std::vector<char> root_seen(static_cast<std::size_t>(fibers), 0);
  for (int f = 0; f < fibers; ++f) {
    const int root = sets.find(f);
    if (root_seen[root]) continue;
    root_seen[root] = 1;
    const int size = sets.size(root);
    if (size >= 2) components.push_back({root, size, f});
  }
  std::sort(components.begin(), components.end(), [](const Component& x, const Component& y) {
    return x.size != y.size ? x.size > y.size : x.first_fiber < y.first_fiber;
  });

  Flocs flocs;
  flocs.fibers = fibers;
  flocs.sizes.reserve(components.size());
  std::vector<int> id_of_root(static_cast<std::size_t>(fibers), -1);
  for (std::size_t k = 0; k < components.size(); ++k) {
    id_of_root[components[k].root] = static_cast<int>(k);
    flocs.sizes.push_back(components[k].size);
  }
  flocs.floc_of_fiber.resize(static_cast<std::size_t>(fibers));
  for (int f = 0; f < fibers; ++f) flocs.floc_of_fiber[f] = id_of_root[sets.find(f)];
  return flocs;
}

}  // namespace flocsim
