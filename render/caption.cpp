#include "render/caption.h"

#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#include <fmt/format.h>
#include <stb/stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace flocsim::render {
namespace {

// Decodes UTF-8; malformed bytes become U+FFFD so a bad caption never aborts a render.
std::vector<int> codepoints(std::string_view utf8) {
  std::vector<int> out;
  for (std::size_t i = 0; i < utf8.size();) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    const int length = c < 0x80           ? 1
                       : (c >> 5) == 0x6  ? 2
                       : (c >> 4) == 0xe  ? 3
                       : (c >> 3) == 0x1e ? 4
                                          : 0;
    if (length == 0 || i + std::size_t(length) > utf8.size()) {
      out.push_back(0xfffd);
      ++i;
      continue;
    }
    int cp = length == 1 ? c : c & (0x7f >> length);
    bool valid = true;
    for (int k = 1; k < length; ++k) {
      const auto cont = static_cast<unsigned char>(utf8[i + std::size_t(k)]);
      valid = valid && (cont >> 6) == 0x2;
      cp = (cp << 6) | (cont & 0x3f);
    }
    out.push_back(valid ? cp : 0xfffd);
    i += valid ? std::size_t(length) : 1;
  }
  return out;
}

}  // namespace

struct Font::Impl {
  std::vector<unsigned char> ttf;
  stbtt_fontinfo info{};
  int ascent = 0, descent = 0, line_gap = 0;  // font units
};

Font::Font(const std::string& path) : impl_(std::make_unique<Impl>()) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    throw std::runtime_error(
        fmt::format("font {} not found (on Debian: apt-get install fonts-dejavu-core)", path));
  }
  impl_->ttf.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  if (!stbtt_InitFont(&impl_->info, impl_->ttf.data(),
                      stbtt_GetFontOffsetForIndex(impl_->ttf.data(), 0))) {
    throw std::runtime_error(
        fmt::format("font {} is not a TrueType font stb_truetype can read", path));
  }
  stbtt_GetFontVMetrics(&impl_->info, &impl_->ascent, &impl_->descent, &impl_->line_gap);
}

Font::~Font() = default;

int Font::text_width(std::string_view utf8, double pixel_height) const {
  const float scale = stbtt_ScaleForPixelHeight(&impl_->info, float(pixel_height));
  const std::vector<int> text = codepoints(utf8);
  float x = 0.0f;
  for (std::size_t i = 0; i < text.size(); ++i) {
    int advance = 0, bearing = 0;
    stbtt_GetCodepointHMetrics(&impl_->info, text[i], &advance, &bearing);
    x += scale * float(advance);
    if (i + 1 < text.size())
      x += scale * float(stbtt_GetCodepointKernAdvance(&impl_->info, text[i], text[i + 1]));
  }
  return int(std::ceil(x));
}

void Font::draw(Image& image, int x, int y, std::string_view utf8, double pixel_height,
                Rgba color) const {
  const stbtt_fontinfo& info = impl_->info;
  const float scale = stbtt_ScaleForPixelHeight(&info, float(pixel_height));
  const float baseline = float(y) + scale * float(impl_->ascent);
  const std::vector<int> text = codepoints(utf8);
  float pen = float(x);
  std::vector<unsigned char> coverage;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const float shift_x = pen - std::floor(pen);  // subpixel pen position keeps spacing even
    int x0, y0, x1, y1;
    stbtt_GetCodepointBitmapBoxSubpixel(&info, text[i], scale, scale, shift_x, 0.0f, &x0, &y0, &x1,
                                        &y1);
    const int w = x1 - x0, h = y1 - y0;
    if (w > 0 && h > 0) {
      coverage.assign(std::size_t(w) * std::size_t(h), 0);
      stbtt_MakeCodepointBitmapSubpixel(&info, coverage.data(), w, h, w, scale, scale, shift_x,
                                        0.0f, text[i]);
      const int ox = int(std::floor(pen)) + x0;
      const int oy = int(std::floor(baseline)) + y0;
      for (int gy = 0; gy < h; ++gy) {
        const int py = oy + gy;
        if (py < 0 || py >= image.height) continue;
        for (int gx = 0; gx < w; ++gx) {
          const int px = ox + gx;
          if (px < 0 || px >= image.width) continue;
          const int a =
              coverage[std::size_t(gy) * std::size_t(w) + std::size_t(gx)] * color[3] / 255;
          std::uint8_t* p = image.pixel(px, py);
          for (int c = 0; c < 3; ++c)
            p[c] = std::uint8_t((color[c] * a + p[c] * (255 - a) + 127) / 255);
        }
      }
    }
    int advance = 0, bearing = 0;
    stbtt_GetCodepointHMetrics(&info, text[i], &advance, &bearing);
    pen += scale * float(advance);
    if (i + 1 < text.size())
      pen += scale * float(stbtt_GetCodepointKernAdvance(&info, text[i], text[i + 1]));
  }
}

void draw_caption(Image& image, const std::vector<std::string>& lines, const Font& font,
                  double pixel_height) {
  if (lines.empty()) return;
  if (pixel_height <= 0.0) pixel_height = std::max(11.0, image.height / 32.0);
  const int line_step = int(std::lround(pixel_height * 1.25));
  const int margin = int(std::lround(pixel_height * 0.5));
  int widest = 0;
  for (const std::string& line : lines)
    widest = std::max(widest, font.text_width(line, pixel_height));
  // Translucent band, 80% white over the scene: margin, the lines, margin.
  const int text_height = (int(lines.size()) - 1) * line_step + int(std::lround(pixel_height));
  const int band_w = std::min(image.width, widest + 2 * margin);
  const int band_h = std::min(image.height, text_height + 2 * margin);
  for (int py = 0; py < band_h; ++py)
    for (int px = 0; px < band_w; ++px) {
      std::uint8_t* p = image.pixel(px, py);
      for (int c = 0; c < 3; ++c) p[c] = std::uint8_t((255 * 4 + p[c] + 2) / 5);
    }
  for (std::size_t i = 0; i < lines.size(); ++i)
    font.draw(image, margin, margin + int(i) * line_step, lines[i], pixel_height);
}

}  // namespace flocsim::render
