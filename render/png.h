// PNG files through libpng: 8-bit RGBA out; any PNG in, converted to 8-bit RGBA.
#pragma once

#include <string>

#include "render/image.h"

namespace flocsim::render {

// Throws std::runtime_error naming the path on any I/O or format failure.
void write_png(const std::string& path, const Image& image);
Image read_png(const std::string& path);

}  // namespace flocsim::render
