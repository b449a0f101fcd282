#include "render/panel.h"

#include <algorithm>
#include <cmath>

#include "render/caption.h"

namespace flocsim::render {

std::string view_label(View view) {
  switch (view) {
    case View::iso: return "iso";
    case View::flow_gradient: return "flow–gradient (x right, z up)";
    case View::flow_vorticity: return "flow–vorticity (x right, y up)";
  }
  return "?";
}

Image render_panel(Renderer& renderer, const Frame& frame, const RenderOptions& options) {
  std::vector<Image> views;
  for (const View view : panel_views) {
    RenderOptions o = options;
    o.view = view;
    if (view != View::iso) o.caption.clear();
    views.push_back(renderer.render(frame, o));
  }
  const int w = options.width, h = options.height;
  const int padding = std::max(6, w / 60);
  const int label_height = std::max(12, h / 22);
  const int label_band = static_cast<int>(std::lround(1.6 * label_height));
  Image panel(padding + 3 * (w + padding), padding + h + label_band);
  const Font font;
  for (int i = 0; i < 3; ++i) {
    const Image& view = views[static_cast<std::size_t>(i)];
    const int x0 = padding + i * (w + padding);
    for (int y = 0; y < h; ++y)
      std::copy_n(view.pixel(0, y), std::size_t(w) * 4, panel.pixel(x0, padding + y));
    const std::string label = view_label(panel_views[i]);
    const int text_x = x0 + std::max(0, (w - font.text_width(label, label_height)) / 2);
    font.draw(panel, text_x, padding + h + (label_band - label_height) / 2, label, label_height);
  }
  return panel;
}

}  // namespace flocsim::render
