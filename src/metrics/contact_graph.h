// Fiber contact graph: contacts per fiber <n_c> and flocs (DESIGN §5, paper Sec. 3.1, Fig. 4b).
//
// Contacts arrive as segment pairs (segment s belongs to fiber s / N_seg, or to the fiber a
// polydisperse state's table gives: SegmentFibers). A contact between two
// segments of the same fiber is not a fiber-fiber contact: it neither counts in <n_c> nor links
// anything in the graph. Each contact is expected once in the list (i, j or j, i, not both).
#pragma once

#include <span>
#include <vector>

#include "model/state.h"

namespace flocsim {

// Which fiber a segment belongs to: every fiber of segments_per_fiber segments, or a table.
class SegmentFibers {
 public:
  // Throws std::invalid_argument unless segments_per_fiber > 0.
  SegmentFibers(int segments_per_fiber);  // NOLINT: a count converts, as the uniform layout
  explicit SegmentFibers(std::span<const int> fiber_of_segment)
      : table_(fiber_of_segment) {}
  explicit SegmentFibers(const State& s);
  int operator()(int segment) const {
    return segments_per_fiber_ > 0 ? segment / segments_per_fiber_ : table_[segment];
  }

 private:
  int segments_per_fiber_ = 0;
  std::span<const int> table_;
};

struct SegmentPair {
  int i;  // segment index
  int j;  // segment index
};

struct FiberPair {
  int a;  // fiber index
  int b;  // fiber index
};

// Segment-segment contacts between different fibers.
int inter_fiber_contacts(std::span<const SegmentPair> contacts, const SegmentFibers& fiber_of);

// <n_c> = 2 N_contacts / N_fib, N_contacts counting inter-fiber segment-segment contacts only.
// Throws std::invalid_argument unless fibers > 0.
double contacts_per_fiber(std::span<const SegmentPair> contacts, const SegmentFibers& fiber_of,
                          int fibers);

// Distinct pairs of different fibers with at least one segment contact, a < b, sorted.
std::vector<FiberPair> fibers_in_contact(std::span<const SegmentPair> contacts,
                                         const SegmentFibers& fiber_of);

// Flocs: connected components of the contact graph with two or more fibers.
struct Flocs {
  int fibers = 0;                  // N_fib
  std::vector<int> floc_of_fiber;  // floc id per fiber; -1: touches no other fiber
  // Fibers per floc, by floc id. Ids run 0.. by decreasing size, ties broken by the smallest
  // fiber index in the floc, so the numbering depends only on the graph.
  std::vector<int> sizes;

  int count() const { return static_cast<int>(sizes.size()); }
  // Fraction of all fibers in the largest floc; 0 without flocs.
  double largest_share() const;
};

// Components by union–find over `contacts` (fiber pairs; a == b is ignored). Throws
// std::out_of_range for a fiber index outside [0, fibers).
Flocs find_flocs(int fibers, std::span<const FiberPair> contacts);

}  // namespace flocsim
