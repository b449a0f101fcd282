# Run at every build (the flocsim_version target, cmake/flocsim_version.cmake): writes
# OUT = flocsim_version.h with FLOCSIM_VERSION, the project version and the git commit of the
# working tree as it is being built, "+g<commit>" and "-dirty" where it differs from that commit.
# The file is rewritten only when the string changes, so an unchanged tree rebuilds nothing.
# Inputs: PROJECT_VERSION, SOURCE_DIR, OUT.
set(version "${PROJECT_VERSION}")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE status)
  if(status EQUAL 0)
    set(version "${PROJECT_VERSION}+g${commit}")
    # Tracked files only: build outputs and runs under ignored paths do not make a tree dirty.
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD --
                    WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE dirty)
    if(NOT dirty EQUAL 0)
      string(APPEND version "-dirty")
    endif()
  endif()
endif()
set(text "// Generated at build time by cmake/write_flocsim_version.cmake: do not edit.\n#pragma once\n#define FLOCSIM_VERSION \"${version}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
  message(STATUS "flocsim version ${version}")
endif()
