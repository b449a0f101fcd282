// Caption text: the font loads, text lands where it is drawn, a missing font is a clear error.
#include "render/caption.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace flocsim::render {
namespace {

// Pixels darker than mid grey inside [x0, x1) x [y0, y1).
int dark_pixels(const Image& image, int x0, int y0, int x1, int y1) {
  int count = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) count += image.pixel(x, y)[0] < 128;
  return count;
}

TEST(Caption, TextIsDrawnTopLeftAndWidthGrowsWithLength) {
  const Font font;
  EXPECT_GT(font.text_width("strain 12.5", 16), font.text_width("strain", 16));
  EXPECT_GT(font.text_width("S_eff = 0.04, γ = 3", 16), 0);  // UTF-8 Greek from DejaVu
  Image image(200, 100);
  draw_caption(image, {"fig3a", "strain 12.5"}, font, 16);
  const int in_corner = dark_pixels(image, 0, 0, 100, 50);
  EXPECT_GT(in_corner, 40);
  EXPECT_EQ(dark_pixels(image, 0, 50, 200, 100), 0);   // two 16 px lines end above y = 50
  EXPECT_EQ(dark_pixels(image, 120, 0, 200, 100), 0);  // and left of x = 120
}

TEST(Caption, MissingFontNamesThePath) {
  try {
    const Font font("/nonexistent/font.ttf");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/font.ttf"), std::string::npos) << e.what();
  }
}

TEST(Caption, MalformedUtf8DoesNotThrow) {
  const Font font;
  Image image(64, 32);
  EXPECT_NO_THROW(font.draw(image, 0, 0, std::string("a\xff\xc3"), 12));
}

}  // namespace
}  // namespace flocsim::render
