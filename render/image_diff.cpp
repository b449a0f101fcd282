#include "render/image_diff.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace flocsim::render {

ImageDiff diff_images(const Image& a, const Image& b, Image* diff_out) {
  if (a.width != b.width || a.height != b.height)
    throw std::invalid_argument(fmt::format("diff_images: sizes differ ({}x{} vs {}x{})", a.width,
                                            a.height, b.width, b.height));
  if (diff_out) *diff_out = Image(a.width, a.height);
  const std::size_t pixels = std::size_t(a.width) * std::size_t(a.height);
  std::size_t over = 0;
  double sum_squares = 0.0;  // in units of (1/255)^2
  for (std::size_t p = 0; p < pixels; ++p) {
    const std::uint8_t* pa = &a.rgba[4 * p];
    const std::uint8_t* pb = &b.rgba[4 * p];
    int largest = 0;
    for (int c = 0; c < 4; ++c) {
      const int d = std::abs(int(pa[c]) - int(pb[c]));
      largest = std::max(largest, d);
      sum_squares += double(d * d);
    }
    if (largest > 16) ++over;
    if (diff_out) {
      std::uint8_t* out = &diff_out->rgba[4 * p];
      if (largest > 16) {
        out[0] = 255, out[1] = 0, out[2] = 0;
      } else if (largest > 0) {
        out[0] = 255, out[1] = 170, out[2] = 170;
      } else {
        const int luma = (299 * pa[0] + 587 * pa[1] + 114 * pa[2]) / 1000;
        const auto faded = std::uint8_t(255 - (255 - luma) / 4);
        out[0] = out[1] = out[2] = faded;
      }
    }
  }
  if (pixels == 0) return {};
  return {double(over) / double(pixels), std::sqrt(sum_squares / (4.0 * double(pixels))) / 255.0};
}

}  // namespace flocsim::render
