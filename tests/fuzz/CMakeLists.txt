# libFuzzer harnesses (clang only: -DFLOCSIM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14, in a build
# folder of their own; scripts/fuzz.sh builds and runs them). The sources under test are
# compiled here with AddressSanitizer and the fuzzer's coverage instrumentation.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLOCSIM_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)

file(GLOB fuzzed_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/model/*.cpp
     ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
add_library(flocsim_fuzzed STATIC ${fuzzed_sources})
target_include_directories(flocsim_fuzzed PUBLIC ${PROJECT_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_options(flocsim_fuzzed PUBLIC -fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g)
target_link_libraries(flocsim_fuzzed PUBLIC Eigen3::Eigen fmt::fmt ${HDF5_C_LIBRARIES}
                                            tomlplusplus::tomlplusplus flocsim_options
                                            flocsim_version_header)

foreach(name scene_fuzzer trajectory_fuzzer)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE flocsim_fuzzed flocsim_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address)
endforeach()
