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

}  // namespace flocsim
