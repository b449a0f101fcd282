// 8-bit RGBA raster, top row first (the first row is the top of the picture).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace flocsim::render {

using Rgba = std::array<std::uint8_t, 4>;

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4, row-major, top row first

  Image() = default;
  Image(int w, int h, Rgba fill = {255, 255, 255, 255});

  std::uint8_t* pixel(int x, int y) { return rgba.data() + (std::size_t(y) * width + x) * 4; }
  const std::uint8_t* pixel(int x, int y) const {
    return rgba.data() + (std::size_t(y) * width + x) * 4;
  }
  bool operator==(const Image&) const = default;
};

}  // namespace flocsim::render
