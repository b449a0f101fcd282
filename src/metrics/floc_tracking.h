// Floc identities over time: flocs matched from frame to frame by the fibers they share, so a
// floc keeps one id while it lives, with the births, deaths, merges and splits between frames.
//
// Each frame gives a floc label per fiber (find_flocs(): -1 for a fiber touching no other; the
// labels themselves are ranks by size and carry no identity). Between frames k-1 and k, with
// overlap(O, N) = fibers in old floc O and new floc N:
//   heir(O)   = the new floc that received most of O's fibers (none: all became isolated);
//   parent(N) = the old floc that gave most of N's fibers (none: all were isolated).
// N continues O's id iff parent(N) = O and heir(O) = N. Then
//   birth  N has no parent;
//   death  O has no heir;
//   merge  two or more old flocs have N as heir (or parent(N) differs from the one): the merge
//          lists them all, N continues its parent's id and the others' ids end;
//   split  two or more new flocs have O as parent (or heir(O) among them differs): the split
//          lists them all, heir(O) keeps O's id and the others take new ids.
// A fiber that moves from one floc to another without changing which floc holds most of each
// records no event. Every id ends exactly once: by a death, in a merge, or alive at the end.
//
// Ties (equal overlaps) go to the larger floc, then to the older id (parent) or the floc holding
// the fiber of smallest index (heir); new ids are handed out by decreasing size, then smallest
// fiber index. So ids depend on fiber order only through exact ties, and never on the labels.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace flocsim {

enum class FlocEventKind { birth, death, merge, split };
const char* to_string(FlocEventKind kind);

struct FlocEvent {
  FlocEventKind kind;
  int frame = 0;       // the event happened between frames frame - 1 and frame
  double strain = 0.0;  // strain of `frame`
  // Tracked ids: birth {} -> {new}; death {old} -> {}; merge {olds} -> {continued id};
  // split {old} -> {heir (keeps the id), new ids...}. Sorted, except a split's heir first.
  std::vector<int> from, to;
};

struct FlocLifetime {
  int id = 0;
  int first_frame = 0;  // frame where it is first seen
  int last_frame = 0;   // frame where it is last seen
  double born_strain = 0.0, last_strain = 0.0;
  bool alive_at_end = false;  // still present in the last frame (lifetime censored)
  int max_size = 0;           // most fibers it held in one frame
  double lifetime() const { return last_strain - born_strain; }
};

struct FlocTracking {
  // Per frame, the tracked id of each fiber's floc (-1: isolated). Ids run 0, 1, ... in order of
  // appearance; lifetimes[id] describes id.
  std::vector<std::vector<int>> floc_id;
  std::vector<FlocEvent> events;  // by frame, then kind, then first id
  std::vector<FlocLifetime> lifetimes;
};

// labels[k][f]: frame k's floc label of fiber f (any non-negative integers, -1 isolated);
// strains[k]: frame k's strain. Throws std::invalid_argument when the frames disagree in fiber
// count or the two spans in length.
FlocTracking track_flocs(std::span<const std::vector<int>> labels, std::span<const double> strains);

// {"events": [...], "lifetimes": [...]} as a JSON object (no trailing newline).
std::string to_json(const FlocTracking& tracking);

}  // namespace flocsim
