#include "render/contact_sheet.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/caption.h"

namespace flocsim::render {

ContactSheetLayout contact_sheet_layout(const std::vector<Image>& images, int columns) {
  if (columns < 1)
    throw std::invalid_argument(fmt::format("contact sheet: columns = {} < 1", columns));
  ContactSheetLayout layout;
  layout.columns = columns;
  layout.rows = (int(images.size()) + columns - 1) / columns;
  for (const Image& image : images) {
    layout.cell_width = std::max(layout.cell_width, image.width);
    layout.cell_height = std::max(layout.cell_height, image.height);
  }
  layout.label_height = std::max(12, layout.cell_height / 18);
  layout.label_band = int(std::lround(1.6 * layout.label_height));
  layout.padding = std::max(8, layout.cell_width / 40);
  layout.width = layout.padding + columns * (layout.cell_width + layout.padding);
  layout.height =
      layout.padding + layout.rows * (layout.cell_height + layout.label_band + layout.padding);
  return layout;
}

std::string panel_letter(int index) {
  std::string letters;
  for (int i = index + 1; i > 0; i = (i - 1) / 26)
    letters.insert(letters.begin(), char('a' + (i - 1) % 26));
  return "(" + letters + ")";
}

Image contact_sheet(const std::vector<Image>& images, const std::vector<std::string>& labels,
                    int columns) {
  if (!labels.empty() && labels.size() != images.size())
    throw std::invalid_argument(
        fmt::format("contact sheet: {} labels for {} images", labels.size(), images.size()));
  const ContactSheetLayout layout = contact_sheet_layout(images, columns);
  Image sheet(layout.width, layout.height);
  if (images.empty()) return sheet;
  const Font font;
  for (int i = 0; i < int(images.size()); ++i) {
    const Image& image = images[std::size_t(i)];
    const int x0 = layout.cell_x(i) + (layout.cell_width - image.width) / 2;
    const int y0 = layout.cell_y(i) + (layout.cell_height - image.height) / 2;
    for (int y = 0; y < image.height; ++y)
      std::copy_n(image.pixel(0, y), std::size_t(image.width) * 4, sheet.pixel(x0, y0 + y));
    const std::string label =
        labels.empty() ? panel_letter(i) : panel_letter(i) + " " + labels[std::size_t(i)];
    const int text_width = font.text_width(label, layout.label_height);
    const int text_x = layout.cell_x(i) + std::max(0, (layout.cell_width - text_width) / 2);
    const int text_y =
        layout.cell_y(i) + layout.cell_height + (layout.label_band - layout.label_height) / 2;
    font.draw(sheet, text_x, text_y, label, layout.label_height);
  }
  return sheet;
}

}  // namespace flocsim::render
