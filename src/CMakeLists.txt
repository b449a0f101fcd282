# The engine: model, dynamics, metrics (flocsim_core), file I/O (flocsim_io) and the analysis of
# whole trajectories (flocsim_analysis).
# One .h/.cpp pair per concept; new files in these folders are picked up automatically.
file(GLOB flocsim_core_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp)
add_library(flocsim_core STATIC ${flocsim_core_sources})
target_include_directories(flocsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flocsim_core PUBLIC Eigen3::Eigen fmt::fmt Threads::Threads flocsim_options
                                   PRIVATE flocsim_warnings)
# The engine parallelises over clusters itself (dynamics/worker_pool.h, one thread each); Eigen
# must not start threads of its own inside them.
target_compile_definitions(flocsim_core PUBLIC EIGEN_DONT_PARALLELIZE)

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
file(GLOB flocsim_io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
if(flocsim_io_sources)
  add_library(flocsim_io STATIC ${flocsim_io_sources})
  target_include_directories(flocsim_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(flocsim_io PUBLIC flocsim_core ${HDF5_C_LIBRARIES} tomlplusplus::tomlplusplus
                                   PRIVATE flocsim_warnings)
endif()
# The trajectory's /h5md/creator version (flocsim_version.h, written at build time); only
# h5md.cpp includes it, so only it is rebuilt when the version changes.
if(TARGET flocsim_io)
  target_link_libraries(flocsim_io PRIVATE flocsim_version_header)
endif()

# Metrics of whole trajectories (g(r) over the steady-state window, <n_c>, flocs): reads through
# flocsim_io, so that io itself depends on no metric.
file(GLOB flocsim_analysis_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*.cpp)
add_library(flocsim_analysis STATIC ${flocsim_analysis_sources})
target_link_libraries(flocsim_analysis PUBLIC flocsim_io PRIVATE flocsim_warnings)
