# Writes OUTPUT: a C++ file defining flocsim::render::embedded_shader(name) over the GLSL files
# in SOURCES (a ;-list), each as a raw string literal keyed by its file name.
set(body "")
foreach(source ${SOURCES})
  get_filename_component(name ${source} NAME)
  file(READ ${source} text)
  string(FIND "${text}" ")glsl\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${source} contains the raw-string delimiter )glsl\"")
  endif()
  string(APPEND body "    {\"${name}\", R\"glsl(${text})glsl\"},\n")
endforeach()
file(WRITE ${OUTPUT}
"// Generated from shaders/ by render/embed_shaders.cmake.
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include \"render/shader.h\"

namespace flocsim::render {

std::string_view embedded_shader(std::string_view name) {
  static constexpr std::pair<std::string_view, std::string_view> shaders[] = {
${body}  };
  for (const auto& [file, text] : shaders)
    if (file == name) return text;
  throw std::runtime_error(\"no embedded shader named \" + std::string(name));
}

}  // namespace flocsim::render
")
