# The engine version recorded in every trajectory (/h5md/creator) and sweep table: the project
# version and the git commit at configure time, "+g<commit>" ("-dirty": uncommitted changes then).
# A commit re-runs the configure step, so the recorded commit follows HEAD.
set(FLOCSIM_VERSION_STRING "${PROJECT_VERSION}")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE flocsim_git_commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE flocsim_git_status)
  if(flocsim_git_status EQUAL 0)
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD --
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE flocsim_git_dirty)
    set(FLOCSIM_VERSION_STRING "${PROJECT_VERSION}+g${flocsim_git_commit}")
    if(NOT flocsim_git_dirty EQUAL 0)
      string(APPEND FLOCSIM_VERSION_STRING "-dirty")
    endif()
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --symbolic-full-name HEAD
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE flocsim_git_ref
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    foreach(ref HEAD ${flocsim_git_ref})
      execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --path-format=absolute --git-path ${ref}
                      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE flocsim_git_file
                      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(EXISTS "${flocsim_git_file}")
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${flocsim_git_file}")
      endif()
    endforeach()
  endif()
endif()
message(STATUS "flocsim version ${FLOCSIM_VERSION_STRING}")
