// Whether a group of fibers holds together: the fibers of the largest contact cluster, and how
// far apart their centres are. For the star test floc of Fig. 5 (dynamics/star_floc.h): the star
// is intact while its five fibers form one cluster; the largest centre distance, against its
// value at the start, says how far a dispersed star has come apart (and how much an intact one
// has been deformed).
#pragma once

#include <span>

#include "dynamics/box.h"
#include "metrics/contact_graph.h"
#include "model/state.h"

namespace flocsim {

// Largest distance between two fiber centres of mass, through the box's minimum image [b]; 0
// for fewer than two fibers. Bounded by the box (sqrt(3)/2 side): it measures a separation
// only while that stays below half the box.
double largest_center_distance(const State& s, const LeesEdwardsBox& box);

struct Cohesion {
  int fibers = 0;
  int largest_cluster = 0;               // fibers in the largest contact cluster; 1 if none touch
  double largest_center_distance = 0.0;  // [b]
  bool intact() const { return fibers > 0 && largest_cluster == fibers; }  // one cluster
};

// From the inter-fiber contacts of `s` (segment pairs, as NeighborSearch finds them).
Cohesion cohesion(const State& s, const LeesEdwardsBox& box, std::span<const SegmentPair> contacts);

}  // namespace flocsim
