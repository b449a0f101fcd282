#include "render/frame.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace flocsim::render {

int validate_frame(const Frame& frame) {
  const std::size_t segments = frame.position.size();
  if (frame.orientation.size() != segments || frame.fiber_index.size() != segments)
    throw std::invalid_argument(
        fmt::format("frame: position, orientation and fiber_index must have one entry per segment "
                    "(sizes {}, {}, {})",
                    segments, frame.orientation.size(), frame.fiber_index.size()));
  if (!(frame.box_edges.minCoeff() > 0.0))
    throw std::invalid_argument(fmt::format("frame: box_edges must be positive, got ({}, {}, {})",
                                            frame.box_edges.x(), frame.box_edges.y(),
                                            frame.box_edges.z()));
  if (!(frame.segment_half_length >= 0.0) || !(frame.radius > 0.0))
    throw std::invalid_argument(
        fmt::format("frame: need segment_half_length >= 0 and radius > 0, got {} and {}",
                    frame.segment_half_length, frame.radius));
  if (!std::isfinite(frame.le_offset))
    throw std::invalid_argument("frame: le_offset is not finite");
  int fibers = 0;
  for (std::size_t i = 0; i < segments; ++i) {
    const int f = frame.fiber_index[i];
    // Fibers are numbered in order of appearance: a segment continues its fiber or starts the next.
    const bool continues = i > 0 && f == frame.fiber_index[i - 1];
    if (!continues && f != fibers)
      throw std::invalid_argument(fmt::format(
          "frame: fiber_index[{}] = {}: fibers must be contiguous and numbered 0, 1, 2, ...", i,
          f));
    if (!continues) ++fibers;
  }
  if (!frame.fiber_class.empty() &&
      frame.fiber_class.size() != static_cast<std::size_t>(fibers))
    throw std::invalid_argument(fmt::format("frame: fiber_class has {} entries for {} fibers",
                                            frame.fiber_class.size(), fibers));
  if (!frame.floc_id.empty() && frame.floc_id.size() != static_cast<std::size_t>(fibers))
    throw std::invalid_argument(
        fmt::format("frame: floc_id has {} entries for {} fibers", frame.floc_id.size(), fibers));
  return fibers;
}

}  // namespace flocsim::render
