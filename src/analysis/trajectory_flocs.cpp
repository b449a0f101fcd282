#include "analysis/trajectory_flocs.h"

#include <algorithm>

#include <fmt/format.h>

namespace flocsim {

std::vector<int> TrajectoryFlocs::ids_at_frame(std::int64_t k) const {
  const auto it = std::lower_bound(frame_of_entry.begin(), frame_of_entry.end(), k);
  if (it == frame_of_entry.end() || *it != k) return {};
  return tracking.floc_id[static_cast<std::size_t>(it - frame_of_entry.begin())];
}

TrajectoryFlocs track_trajectory_flocs(const TrajectoryReader& reader) {
  TrajectoryFlocs out;
  const Series ids = reader.read_series("/particles/fibers/floc_id");
  const Series offsets = reader.read_observable("lees_edwards_offset");  // one entry per frame
  const std::size_t fibers = static_cast<std::size_t>(reader.fibers());
  if (ids.values.size() != ids.step.size() * fibers)
    throw TrajectoryError(fmt::format("/particles/fibers/floc_id holds {} values for {} entries of {} fibers",
                                      ids.values.size(), ids.step.size(), fibers));
  std::vector<std::vector<int>> labels;
  for (std::size_t e = 0; e < ids.step.size(); ++e) {
    const auto frame = std::lower_bound(offsets.step.begin(), offsets.step.end(), ids.step[e]);
    if (frame == offsets.step.end() || *frame != ids.step[e])
      throw TrajectoryError(fmt::format(
          "/particles/fibers/floc_id entry {} is at step {}, which is no frame of the trajectory", e,
          ids.step[e]));
    out.frame_of_entry.push_back(frame - offsets.step.begin());
    out.strain.push_back(ids.time[e]);
    std::vector<int> l(fibers);
    for (std::size_t f = 0; f < fibers; ++f) l[f] = static_cast<int>(ids.values[e * fibers + f]);
    labels.push_back(std::move(l));
  }
  out.tracking = track_flocs(labels, out.strain);
  const auto frame_of = [&](int entry) {
    return static_cast<int>(out.frame_of_entry[static_cast<std::size_t>(entry)]);
  };
  for (FlocEvent& e : out.tracking.events) e.frame = frame_of(e.frame);
  for (FlocLifetime& l : out.tracking.lifetimes) {
    l.first_frame = frame_of(l.first_frame);
    l.last_frame = frame_of(l.last_frame);
  }
  return out;
}

void add_floc_tracking(const TrajectoryFlocs& flocs, AnalysisRecord& record) {
  const FlocTracking& t = flocs.tracking;
  Array events{{0, 5}, {}};
  for (std::size_t e = 0; e < t.events.size(); ++e) {
    const FlocEvent& ev = t.events[e];
    for (int side = 0; side < 2; ++side)
      for (const int id : side == 0 ? ev.from : ev.to) {
        events.values.insert(events.values.end(), {double(e), ev.strain, double(ev.kind),
                                                   double(side), double(id)});
        ++events.shape[0];
      }
  }
  Array lifetimes{{t.lifetimes.size(), 5}, {}};
  for (const FlocLifetime& l : t.lifetimes)
    lifetimes.values.insert(lifetimes.values.end(), {double(l.id), l.born_strain, l.last_strain,
                                                     l.alive_at_end ? 1.0 : 0.0, double(l.max_size)});
  if (events.shape[0] > 0) record.datasets["floc_events"] = events;
  if (!t.lifetimes.empty()) record.datasets["floc_lifetimes"] = lifetimes;
  record.attributes["floc_events_count"] = static_cast<std::int64_t>(t.events.size());
}

}  // namespace flocsim
