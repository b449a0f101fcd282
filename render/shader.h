// GLSL programs built from the sources embedded from shaders/ at build time.
#pragma once

#include <string_view>

namespace flocsim::render {

// Text of shaders/<name> as it was when the library was built. Throws std::runtime_error if absent.
std::string_view embedded_shader(std::string_view name);

// Compiles and links a vertex + fragment program in the current GL context; returns its name.
// `defines` (lines such as "#define CLIP_TO_BOX 1\n") go right after each #version line.
// Throws std::runtime_error with the GLSL compiler or linker log on failure.
unsigned build_program(std::string_view vertex_name, std::string_view fragment_name,
                       std::string_view defines = {});

}  // namespace flocsim::render
