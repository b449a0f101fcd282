// Contact detection: candidate segment pairs from the Lees–Edwards cell list, then the exact
// spherocylinder gap (DESIGN §4.5, §4.8).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "dynamics/box.h"
#include "dynamics/cell_list.h"
#include "dynamics/pair_list.h"
#include "dynamics/contacts.h"
#include "dynamics/worker_pool.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

class NeighborSearch {
 public:
  explicit NeighborSearch(const Params& P, int threads = 1);
  NeighborSearch(const Params& P, WorkerPool& pool);  // shares the caller's threads
  ~NeighborSearch();

  // All contacts (h < h_c) between segments of different fibers and non-adjacent segments of
  // one fiber, in deterministic order (by segment pair). Fills geometry only (h, n, G, nz).
  // Where the cutoff exceeds half the box, a pair may touch at several periodic images: each is
  // a contact (with its own nz and G_b), the pair's images in LeesEdwardsBox::for_each_image's
  // order.
  void find(const State& s, const LeesEdwardsBox& box, std::vector<Contact>& contacts);

  // Centre-distance cut-off of candidate pairs: 2l + 2b + h_c [b].
  double cutoff() const { return cutoff_; }
  // Rebuilds of the candidate list since construction (SkinPairList).
  long rebuilds() const { return pairs_list_.rebuilds(); }

  // Skin of the candidate list as a fraction of the cutoff. Exact at any value (pair_list.h);
  // it trades list rebuilds (a cell sweep at cutoff + skin) against the pairs tested per step.
  // Measured (bench/README.md, "Contact search"): fig3a placed and its floc, one thread.
  static constexpr double kSkinOfCutoff = 0.1;

 private:
  // Every image of every pair within the cutoff, into pairs_ (used where 2 cutoff >= box side).
  void find_all_images(const LeesEdwardsBox& box, std::span<const Vec3> centres);

  const Params& P_;
  std::unique_ptr<WorkerPool> own_pool_;
  WorkerPool* pool_;
  double cutoff_;
  std::vector<Contact> candidate_;  // per candidate pair; seg_a < 0 when not in contact
  SkinPairList pairs_list_;
  std::vector<NeighbourPair> pairs_;
  std::vector<Vec3> axes_;
};

}  // namespace flocsim
