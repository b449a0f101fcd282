// Headless renderer of frames (DESIGN §7): fibers as ray-cast capsule impostors with
// Blinn–Phong shading, box edges as thin capsules, optional periodic images cut at the box
// faces, 4x MSAA with per-sample silhouettes, caption text. Same input, same Mesa, same bytes
// (for any thread count).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/context.h"
#include "render/frame.h"
#include "render/image.h"
#include "render/scene.h"

namespace flocsim::render {

struct RenderOptions {
  int width = 800;   // [px]
  int height = 800;  // [px]
  View view = View::iso;
  ColorMode color = ColorMode::per_fiber;
  Eigen::Vector3f single_color{0.80f, 0.76f, 0.66f};  // linear RGB for ColorMode::single
  bool periodic_images = false;  // also draw the images of fibers, cut at the box faces
  bool draw_box = true;
  double box_edge_width = 2.0;       // [px], at the depth of the box centre
  std::vector<std::string> caption;  // lines, top-left
  double caption_height = 0.0;       // [px]; 0 = height / 32
  int samples = 4;                   // MSAA samples per pixel; 1 = no antialiasing
  // Fit the camera to the box and everything drawn (fibers moved out of the box, as whole flocs
  // are), centred on both, instead of to the box alone.
  bool fit_contents = false;
};

class Renderer {
 public:
  // See GlContext for `threads` (llvmpipe's LP_NUM_THREADS, one count per process).
  explicit Renderer(int threads = 1);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Throws std::invalid_argument for a malformed frame or options, std::runtime_error for GL
  // failures (and for a missing font when a caption is asked for).
  Image render(const Frame& frame, const RenderOptions& options);

 private:
  struct Gl;
  GlContext context_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace flocsim::render
