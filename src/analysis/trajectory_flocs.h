// Floc identities of a stored trajectory (metrics/floc_tracking.h), from the floc ids that
// every frame records under /particles/fibers/floc_id (ranks by size, no identity).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/h5md.h"
#include "metrics/floc_tracking.h"

namespace flocsim {

struct TrajectoryFlocs {
  // Tracked over the frames that record floc ids; FlocEvent::frame and FlocLifetime's frames are
  // trajectory frame indices (positions), as `flocsim render --frames` counts them.
  FlocTracking tracking;
  std::vector<std::int64_t> frame_of_entry;  // trajectory frame of each tracking.floc_id entry
  std::vector<double> strain;                // of each entry

  // Tracked floc id per fiber at trajectory frame k; empty when frame k records no floc ids.
  std::vector<int> ids_at_frame(std::int64_t k) const;
};

// Throws TrajectoryError naming the file when the floc ids do not match the frames.
TrajectoryFlocs track_trajectory_flocs(const TrajectoryReader& reader);

// The tracking as /analysis datasets:
//   floc_events     [rows, 5]: event, strain, kind (0 birth, 1 death, 2 merge, 3 split),
//                   side (0 a floc before the event, 1 after), tracked floc id; one row per floc
//                   an event involves (a birth has only an "after" row, a death a "before" row)
//   floc_lifetimes  [flocs, 5]: id, born strain, last strain seen, alive at the end (0/1),
//                   most fibers held
// and the attribute floc_events_count.
void add_floc_tracking(const TrajectoryFlocs& flocs, AnalysisRecord& record);

}  // namespace flocsim
