// Headless OpenGL: an OSMesa 4.5 core-profile context on Mesa's llvmpipe (no X, no GPU).
// GL entry points are exported by libOSMesa itself, so callers declare them with
// GL_GLEXT_PROTOTYPES and <GL/glcorearb.h>.
#pragma once

#include <cstdint>
#include <vector>

struct osmesa_context;

namespace flocsim::render {

class GlContext {
 public:
  // llvmpipe rasterises with `threads` threads (LP_NUM_THREADS); with one, on the drawing thread
  // itself (LP_NUM_THREADS=0), which spares a hand-over to a rasteriser thread and back at
  // every flush (costly when several processes share the cores). Mesa reads that variable once
  // per process, when the first context is created, so every context of a process must ask for
  // the same count: a different one throws std::invalid_argument. Throws std::runtime_error if
  // OSMesa cannot provide a 4.5 core context.
  explicit GlContext(int threads = 1);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void make_current();
  int threads() const { return threads_; }

 private:
  osmesa_context* context_ = nullptr;
  std::vector<std::uint8_t> default_framebuffer_;  // OSMesa needs one; drawing goes to FBOs
  int threads_;
};

}  // namespace flocsim::render
