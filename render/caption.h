// Text drawn on the CPU with stb_truetype (DejaVu Sans) and composited into an image.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "render/image.h"

namespace flocsim::render {

inline constexpr const char* default_font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

class Font {
 public:
  // Throws std::runtime_error naming the path (and the Debian package) if it cannot be loaded.
  explicit Font(const std::string& path = default_font_path);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  // Width of one line of UTF-8 text [px] at the given pixel height (ascent - descent).
  int text_width(std::string_view utf8, double pixel_height) const;
  // Draws one line with its top-left corner at (x, y) [px, y down], antialiased, clipped.
  void draw(Image& image, int x, int y, std::string_view utf8, double pixel_height,
            Rgba color = {0, 0, 0, 255}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Caption lines in the top-left corner over a translucent white band, so they stay legible
// over the scene. pixel_height <= 0 picks height / 32 (at least 11 px).
void draw_caption(Image& image, const std::vector<std::string>& lines, const Font& font,
                  double pixel_height = 0.0);

}  // namespace flocsim::render
