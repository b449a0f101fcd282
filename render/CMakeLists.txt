# The headless renderer (DESIGN §7): OSMesa llvmpipe context, capsule impostors, camera, captions,
# PNG and image diff. Reads frames only; never links the engine.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)

# GLSL sources become raw string literals in a generated .cpp, so the binary runs from anywhere.
file(GLOB flocsim_shader_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
set(flocsim_embedded_shaders ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${flocsim_embedded_shaders}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${flocsim_embedded_shaders}
          "-DSOURCES=${flocsim_shader_sources}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${flocsim_shader_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

file(GLOB flocsim_render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(flocsim_render STATIC ${flocsim_render_sources} ${flocsim_embedded_shaders})
target_include_directories(flocsim_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flocsim_render PUBLIC Eigen3::Eigen flocsim_options
                                     PRIVATE PkgConfig::OSMESA PNG::PNG fmt::fmt flocsim_warnings)
