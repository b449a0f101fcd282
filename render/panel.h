// One frame from the three cameras side by side: iso, flow–gradient and flow–vorticity, each
// named in a band below it, the frame's caption over the first.
#pragma once

#include <string>
#include <vector>

#include "render/frame.h"
#include "render/image.h"
#include "render/renderer.h"

namespace flocsim::render {

// The views of a panel, left to right, and their labels.
inline constexpr View panel_views[] = {View::iso, View::flow_gradient, View::flow_vorticity};
std::string view_label(View view);

// Renders `frame` with `options` once per view (options.view is ignored; options.caption goes
// on the iso view only) and composes the three. Each view is options.width x options.height;
// the panel is three of them wide plus padding, with a label band below. Throws as
// Renderer::render, and std::runtime_error when the font is missing.
Image render_panel(Renderer& renderer, const Frame& frame, const RenderOptions& options);

}  // namespace flocsim::render
