// Contact sheet layout: panels where the layout says, in reading order, with labels below them.
#include "render/contact_sheet.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace flocsim::render {
namespace {

TEST(ContactSheet, PanelLetters) {
  EXPECT_EQ(panel_letter(0), "(a)");
  EXPECT_EQ(panel_letter(3), "(d)");
  EXPECT_EQ(panel_letter(25), "(z)");
  EXPECT_EQ(panel_letter(26), "(aa)");
}

TEST(ContactSheet, TwoByTwoGridInReadingOrder) {
  const std::vector<Image> images = {
      Image(120, 100, {255, 0, 0, 255}), Image(120, 100, {0, 255, 0, 255}),
      Image(120, 100, {0, 0, 255, 255}), Image(60, 50, {0, 0, 0, 255})};
  const ContactSheetLayout layout = contact_sheet_layout(images, 2);
  EXPECT_EQ(layout.rows, 2);
  EXPECT_EQ(layout.cell_width, 120);
  EXPECT_EQ(layout.cell_height, 100);
  EXPECT_EQ(layout.width, layout.padding + 2 * (120 + layout.padding));
  EXPECT_EQ(layout.height, layout.padding + 2 * (100 + layout.label_band + layout.padding));

  const Image sheet = contact_sheet(images, {"fig3a", "fig3b", "fig3c", "fig3d"}, 2);
  ASSERT_EQ(sheet.width, layout.width);
  ASSERT_EQ(sheet.height, layout.height);
  auto at = [&](int x, int y) {
    return Rgba{sheet.pixel(x, y)[0], sheet.pixel(x, y)[1], sheet.pixel(x, y)[2], 255};
  };
  // Panel centres: red, green (right of red), blue (below red); the small black one centred.
  EXPECT_EQ(at(layout.cell_x(0) + 60, layout.cell_y(0) + 50), (Rgba{255, 0, 0, 255}));
  EXPECT_EQ(at(layout.cell_x(1) + 60, layout.cell_y(1) + 50), (Rgba{0, 255, 0, 255}));
  EXPECT_EQ(at(layout.cell_x(2) + 60, layout.cell_y(2) + 50), (Rgba{0, 0, 255, 255}));
  EXPECT_EQ(at(layout.cell_x(3) + 60, layout.cell_y(3) + 50), (Rgba{0, 0, 0, 255}));
  EXPECT_EQ(at(layout.cell_x(3) + 5, layout.cell_y(3) + 5), (Rgba{255, 255, 255, 255}));  // margin
  EXPECT_EQ(at(layout.cell_x(1) - 1, layout.cell_y(1) + 50),
            (Rgba{255, 255, 255, 255}));  // padding

  // Each label band holds dark text; the padding does not.
  for (int i = 0; i < 4; ++i) {
    int dark = 0;
    for (int y = layout.cell_y(i) + layout.cell_height;
         y < layout.cell_y(i) + layout.cell_height + layout.label_band; ++y)
      for (int x = layout.cell_x(i); x < layout.cell_x(i) + layout.cell_width; ++x)
        dark += sheet.pixel(x, y)[0] < 128;
    EXPECT_GT(dark, 20) << "label of panel " << i;
  }
}

TEST(ContactSheet, BadArgumentsThrow) {
  const std::vector<Image> images = {Image(10, 10)};
  EXPECT_THROW(contact_sheet(images, {"a", "b"}, 1), std::invalid_argument);
  EXPECT_THROW(contact_sheet(images, {}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace flocsim::render
