// PNG round trip and error reporting.
#include "render/png.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace flocsim::render {
namespace {

std::string scratch_path(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(FLOCSIM_BINARY_DIR) / "render-test-output";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Png, RoundTripKeepsEveryByteAndTheRowOrder) {
  Image image(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      std::uint8_t* p = image.pixel(x, y);
      p[0] = std::uint8_t(50 * x), p[1] = std::uint8_t(100 * y), p[2] = 7,
      p[3] = std::uint8_t(255 - x);
    }
  for (const PngEncoding encoding : {PngEncoding::small, PngEncoding::fast}) {
    const std::string path = scratch_path("round_trip.png");
    write_png(path, image, encoding);
    const Image back = read_png(path);
    EXPECT_EQ(back, image);
    EXPECT_EQ(back.pixel(0, 0)[1], 0);  // first row stays first
    EXPECT_EQ(back.pixel(0, 2)[1], 200);
  }
}

TEST(Png, SameImageGivesSameFileBytes) {
  const Image image(16, 16, {10, 20, 30, 255});
  const std::string a = scratch_path("same_a.png"), b = scratch_path("same_b.png");
  write_png(a, image);
  write_png(b, image);
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(a), bytes(b));
}

TEST(Png, ErrorsNameThePath) {
  try {
    read_png("/nonexistent/dir/x.png");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.png"), std::string::npos) << e.what();
  }
  const std::string text = scratch_path("not_a_png.png");
  std::ofstream(text) << "hello";
  EXPECT_THROW(read_png(text), std::runtime_error);
  EXPECT_THROW(write_png("/nonexistent/dir/y.png", Image(2, 2)), std::runtime_error);
  EXPECT_THROW(write_png(scratch_path("empty.png"), Image()), std::runtime_error);
}

}  // namespace
}  // namespace flocsim::render
