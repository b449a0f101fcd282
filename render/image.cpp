#include "render/image.h"

#include <fmt/format.h>

#include <stdexcept>

namespace flocsim::render {

Image::Image(int w, int h, Rgba fill) : width(w), height(h) {
  if (w < 0 || h < 0)
    throw std::invalid_argument(fmt::format("image size {}x{} is negative", w, h));
  rgba.resize(std::size_t(w) * std::size_t(h) * 4);
  for (std::size_t i = 0; i < rgba.size(); i += 4)
    for (std::size_t c = 0; c < 4; ++c) rgba[i + c] = fill[c];
}

}  // namespace flocsim::render
