// Several images composed into a labelled grid, like the paper's Fig. 3 (a)–(d).
#pragma once

#include <string>
#include <vector>

#include "render/image.h"

namespace flocsim::render {

// Cells are as large as the largest image; each image is centred in its cell, its label centred
// in a band below it; `padding` white pixels around and between cells.
struct ContactSheetLayout {
  int columns = 1, rows = 0;
  int cell_width = 0, cell_height = 0;  // [px]
  int label_height = 0;                 // text height of the labels [px]
  int label_band = 0;                   // band below each image for its label [px]
  int padding = 0;                      // [px]
  int width = 0, height = 0;            // the sheet [px]

  int cell_x(int index) const { return padding + (index % columns) * (cell_width + padding); }
  int cell_y(int index) const {
    return padding + (index / columns) * (cell_height + label_band + padding);
  }
};

// Throws std::invalid_argument for columns < 1.
ContactSheetLayout contact_sheet_layout(const std::vector<Image>& images, int columns);

// Panel letter of index i in reading order: "(a)", "(b)", ..., "(z)", "(aa)", ...
std::string panel_letter(int index);

// Panels in reading order, labelled "(a) labels[0]", "(b) labels[1]", ... (letters alone when
// `labels` is empty). Throws std::invalid_argument when labels are given but their count differs
// from the images', std::runtime_error when the font is missing.
Image contact_sheet(const std::vector<Image>& images, const std::vector<std::string>& labels,
                    int columns);

}  // namespace flocsim::render
