// Whole-image comparison by two figures (DESIGN §7), as printed by the image regression tests.
#pragma once

#include "render/image.h"

namespace flocsim::render {

struct ImageDiff {
  double fraction_over_16 = 0.0;  // pixels whose largest channel differs by > 16/255, in [0, 1]
  double rmse = 0.0;              // root mean square difference over all RGBA channels, in [0, 1]
};

// Throws std::invalid_argument when the sizes differ. If diff_out is given it receives a
// picture of the differences: pixels over the threshold red, smaller differences pink, equal
// pixels the first image faded to light grey.
ImageDiff diff_images(const Image& a, const Image& b, Image* diff_out = nullptr);

}  // namespace flocsim::render
