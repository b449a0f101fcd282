// Image diff figures on images with known answers (exact: integer pixel arithmetic).
#include "render/image_diff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace flocsim::render {
namespace {

Image gradient(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = image.pixel(x, y);
      p[0] = std::uint8_t(3 * x), p[1] = std::uint8_t(5 * y), p[2] = std::uint8_t(x + y),
      p[3] = 255;
    }
  return image;
}

TEST(ImageDiff, IdenticalImagesGiveZero) {
  const Image a = gradient(37, 23);
  Image diff;
  const ImageDiff d = diff_images(a, a, &diff);
  EXPECT_EQ(d.fraction_over_16, 0.0);
  EXPECT_EQ(d.rmse, 0.0);
  ASSERT_EQ(diff.width, 37);
  ASSERT_EQ(diff.height, 23);
}

TEST(ImageDiff, OneChangedPixelGivesExactFraction) {
  const Image a = gradient(40, 25);
  Image b = a;
  b.pixel(7, 11)[1] = std::uint8_t(b.pixel(7, 11)[1] + 17);  // > 16/255 in one channel
  Image diff;
  const ImageDiff d = diff_images(a, b, &diff);
  EXPECT_DOUBLE_EQ(d.fraction_over_16, 1.0 / (40 * 25));
  // One channel off by 17 among 4 channels of 1000 pixels.
  EXPECT_DOUBLE_EQ(d.rmse, std::sqrt(17.0 * 17.0 / (4.0 * 40 * 25)) / 255.0);
  EXPECT_EQ(diff.pixel(7, 11)[0], 255);  // marked red
  EXPECT_EQ(diff.pixel(7, 11)[1], 0);
  EXPECT_EQ(diff.pixel(8, 11)[0], diff.pixel(8, 11)[1]);  // unchanged pixels stay grey
}

TEST(ImageDiff, DifferenceOfSixteenIsNotCounted) {
  const Image a = gradient(10, 10);
  Image b = a;
  b.pixel(0, 0)[0] = std::uint8_t(a.pixel(0, 0)[0] + 16);  // exactly the threshold: not over
  const ImageDiff d = diff_images(a, b);
  EXPECT_EQ(d.fraction_over_16, 0.0);
  EXPECT_GT(d.rmse, 0.0);
}

TEST(ImageDiff, BlackAgainstWhiteGivesOne) {
  const Image black(8, 8, {0, 0, 0, 255}), white(8, 8, {255, 255, 255, 255});
  const ImageDiff d = diff_images(black, white);
  EXPECT_EQ(d.fraction_over_16, 1.0);
  EXPECT_DOUBLE_EQ(d.rmse, std::sqrt(3.0 / 4.0));  // three of four channels differ fully
}

TEST(ImageDiff, SizeMismatchThrows) {
  EXPECT_THROW(diff_images(Image(4, 4), Image(4, 5)), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim::render
