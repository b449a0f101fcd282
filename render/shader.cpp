#include "render/shader.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace flocsim::render {
namespace {

std::string info_log(GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program)
    glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  else
    glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  std::string log(std::size_t(std::max(length, 1)), '\0');
  if (is_program)
    glGetProgramInfoLog(object, length, nullptr, log.data());
  else
    glGetShaderInfoLog(object, length, nullptr, log.data());
  return log.c_str();
}

GLuint compile(GLenum stage, std::string_view name, std::string_view defines) {
  std::string source(embedded_shader(name));
  const std::size_t version_end = source.find('\n', source.find("#version"));
  if (version_end == std::string::npos)
    throw std::runtime_error(fmt::format("shaders/{} has no #version line", name));
  source.insert(version_end + 1, defines);
  const GLchar* text = source.data();
  const auto length = GLint(source.size());
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &text, &length);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = info_log(shader, false);
    glDeleteShader(shader);
    throw std::runtime_error(fmt::format("GLSL compile of shaders/{} failed:\n{}", name, log));
  }
  return shader;
}

}  // namespace

unsigned build_program(std::string_view vertex_name, std::string_view fragment_name,
                       std::string_view defines) {
  const GLuint vertex = compile(GL_VERTEX_SHADER, vertex_name, defines);
  GLuint fragment = 0;
  try {
    fragment = compile(GL_FRAGMENT_SHADER, fragment_name, defines);
  } catch (...) {
    glDeleteShader(vertex);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  glDeleteShader(vertex);  // flagged; freed with the program
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    const std::string log = info_log(program, true);
    glDeleteProgram(program);
    throw std::runtime_error(fmt::format("GLSL link of shaders/{} + shaders/{} failed:\n{}",
                                         vertex_name, fragment_name, log));
  }
  return program;
}

}  // namespace flocsim::render
