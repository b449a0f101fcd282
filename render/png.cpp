#include "render/png.h"

#include <fmt/format.h>
#include <png.h>

#include <stdexcept>

namespace flocsim::render {

// libpng's simplified API: no setjmp/longjmp through C++ frames, errors in png_image::message.

void write_png(const std::string& path, const Image& image, PngEncoding encoding) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != std::size_t(image.width) * std::size_t(image.height) * 4)
    throw std::runtime_error(fmt::format("write_png {}: image {}x{} with {} bytes is malformed",
                                         path, image.width, image.height, image.rgba.size()));
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = PNG_FORMAT_RGBA;
  if (encoding == PngEncoding::fast) png.flags |= PNG_IMAGE_FLAG_FAST;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgba.data(), 0, nullptr))
    throw std::runtime_error(fmt::format("write_png {}: {}", path, png.message));
}

Image read_png(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw std::runtime_error(fmt::format("read_png {}: {}", path, png.message));
  png.format = PNG_FORMAT_RGBA;  // any colour type and depth converted to 8-bit RGBA
  Image image(int(png.width), int(png.height));
  if (!png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr)) {
    png_image_free(&png);
    throw std::runtime_error(fmt::format("read_png {}: {}", path, png.message));
  }
  return image;
}

}  // namespace flocsim::render
