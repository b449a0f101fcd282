// PNG files through libpng: 8-bit RGBA out; any PNG in, converted to 8-bit RGBA.
#pragma once

#include <string>

#include "render/image.h"

namespace flocsim::render {

// How write_png weighs speed against size. `fast` is libpng's PNG_IMAGE_FLAG_FAST: on a
// 1024x1024 frame of a dense suspension a quarter of the time of `small`, and even smaller;
// on pictures that are mostly white background (sheets, plots) a quarter of the time, 20-30 %
// larger. Frame sequences take `fast`, single pictures `small`.
enum class PngEncoding { small, fast };

// Throws std::runtime_error naming the path on any I/O or format failure.
void write_png(const std::string& path, const Image& image,
               PngEncoding encoding = PngEncoding::small);
Image read_png(const std::string& path);

}  // namespace flocsim::render
