# Google Benchmark targets, one per *_bench.cpp file. Not run by ctest: run them by hand
# (see bench/README.md for the figures and the commands that produced them).
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE flocsim_core benchmark::benchmark flocsim_warnings)
  target_compile_definitions(${name} PRIVATE FLOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET flocsim_io)
    target_link_libraries(${name} PRIVATE flocsim_io)
  endif()
  if(TARGET flocsim_render)
    target_link_libraries(${name} PRIVATE flocsim_render)
  endif()
endforeach()

# Plain programs that measure and print (no Google Benchmark): *.cpp that are not *_bench.cpp.
file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER tool_sources EXCLUDE REGEX "_bench\\.cpp$")
foreach(src ${tool_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE flocsim_core flocsim_warnings)
endforeach()

# run_case reads scenes and trajectories.
if(TARGET flocsim_io)
  find_package(CLI11 CONFIG REQUIRED)
  target_link_libraries(run_case PRIVATE flocsim_io CLI11::CLI11)
else()
  set_target_properties(run_case PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
