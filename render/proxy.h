// Proxy primitives for the capsule impostors: window-space rectangles that cover a capsule's
// silhouette, drawn as wide lines (one primitive each, where a quad's two triangles would make
// llvmpipe shade the blocks along their shared diagonal twice).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "render/camera.h"
#include "render/scene.h"

namespace flocsim::render {

// The rectangle of `width` [px] centred on the segment start -> end [window px, y up], so that
// the ends are its short sides. Contains every window point whose ray meets the capsule.
struct ProxyLine {
  Eigen::Vector2f start = Eigen::Vector2f::Zero(), end = Eigen::Vector2f::Zero();  // [window px]
  float width = 0.0f;                                                              // [px]
};

// The covering rectangle in a width x height picture, or nothing where the capsule comes so near
// the eye plane (or the eye) that the bound below does not hold; such capsules keep the quads
// of capsule.vert.
std::optional<ProxyLine> proxy_line(const Capsule& capsule, const Camera& camera, int width,
                                    int height);

}  // namespace flocsim::render
