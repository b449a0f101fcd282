#include "render/context.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

namespace flocsim::render {
namespace {

std::mutex process_threads_mutex;
int process_threads = 0;  // llvmpipe's thread count in this process; 0 before the first context

}  // namespace

GlContext::GlContext(int threads) : threads_(threads) {
  if (threads < 1)
    throw std::invalid_argument(fmt::format("renderer threads must be >= 1, got {}", threads));
  {
    const std::lock_guard lock(process_threads_mutex);
    if (process_threads == 0) {
      setenv("LP_NUM_THREADS", std::to_string(threads == 1 ? 0 : threads).c_str(), 1);
      process_threads = threads;
    } else if (process_threads != threads) {
      throw std::invalid_argument(fmt::format(
          "renderer threads = {}, but llvmpipe already runs {} in this process (Mesa reads "
          "LP_NUM_THREADS once per process)",
          threads, process_threads));
    }
  }
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            4,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            5,
                            0};
  context_ = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!context_)
    throw std::runtime_error(
        "OSMesaCreateContextAttribs failed: this Mesa cannot create an OpenGL 4.5 core-profile "
        "context (needs Mesa >= 20 with llvmpipe; Debian package libosmesa6)");
  default_framebuffer_.assign(4, 0);
  make_current();
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 45) {
    OSMesaDestroyContext(context_);
    throw std::runtime_error(fmt::format("OSMesa gave OpenGL {} ({}), need 4.5 core",
                                         version ? version : "?", renderer ? renderer : "?"));
  }
}

GlContext::~GlContext() {
  if (context_) OSMesaDestroyContext(context_);
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(context_, default_framebuffer_.data(), GL_UNSIGNED_BYTE, 1, 1))
    throw std::runtime_error("OSMesaMakeCurrent failed");
}

}  // namespace flocsim::render
