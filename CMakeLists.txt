cmake_minimum_required(VERSION 3.20)
project(flocsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(flocsim_werror_default ON)
else()
  set(flocsim_werror_default OFF)
endif()
option(FLOCSIM_WERROR "Treat warnings as errors" ${flocsim_werror_default})
option(FLOCSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLOCSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FLOCSIM_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(FLOCSIM_BUILD_RENDER "Build the OSMesa renderer" ON)
option(FLOCSIM_FUZZ "Build only the libFuzzer harnesses (clang; scripts/fuzz.sh)" OFF)

# Warnings as an interface target, linked by every flocsim target.
add_library(flocsim_warnings INTERFACE)
target_compile_options(flocsim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wno-sign-conversion)
if(FLOCSIM_WERROR)
  target_compile_options(flocsim_warnings INTERFACE -Werror)
endif()

# Bitwise reproducibility: no fused multiply-add contraction chosen by the compiler.
add_library(flocsim_options INTERFACE)
target_compile_options(flocsim_options INTERFACE -ffp-contract=off)
if(FLOCSIM_SANITIZE)
  target_compile_options(flocsim_options INTERFACE -fsanitize=address,undefined
                                                   -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(flocsim_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

include(cmake/flocsim_version.cmake)  # flocsim_version.h: version and git commit, at build time

if(FLOCSIM_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(src)
if(FLOCSIM_BUILD_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(src/app)

if(FLOCSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLOCSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
