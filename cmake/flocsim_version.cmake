# The engine version recorded in every trajectory (/h5md/creator) and sweep table: the project
# version and the git commit, "+g<commit>" ("-dirty": the tracked files differ from it). It is
# taken at build time, not at configure time, so that a binary built after an edit says so:
# the flocsim_version target runs cmake/write_flocsim_version.cmake on every build and rewrites
# ${FLOCSIM_GENERATED_DIR}/flocsim_version.h only when the string changes. Code that records the
# version includes "flocsim_version.h" (target flocsim_version_header).
set(FLOCSIM_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${FLOCSIM_GENERATED_DIR})
add_custom_target(flocsim_version ALL
                  COMMAND ${CMAKE_COMMAND} -DPROJECT_VERSION=${PROJECT_VERSION}
                          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DOUT=${FLOCSIM_GENERATED_DIR}/flocsim_version.h
                          -P ${PROJECT_SOURCE_DIR}/cmake/write_flocsim_version.cmake
                  BYPRODUCTS ${FLOCSIM_GENERATED_DIR}/flocsim_version.h
                  COMMENT "flocsim version from git"
                  VERBATIM)
add_library(flocsim_version_header INTERFACE)
target_include_directories(flocsim_version_header INTERFACE ${FLOCSIM_GENERATED_DIR})
add_dependencies(flocsim_version_header flocsim_version)
