# One GoogleTest executable per *_test.cpp file, named after it; ctest runs them all.
find_package(GTest REQUIRED)
include(GoogleTest)

function(flocsim_add_tests folder)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main flocsim_warnings)
    target_compile_definitions(${name} PRIVATE
        FLOCSIM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        FLOCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        FLOCSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder}
                         ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  endforeach()
endfunction()

flocsim_add_tests(model flocsim_core)
flocsim_add_tests(dynamics flocsim_core)
flocsim_add_tests(metrics flocsim_core)
if(TARGET flocsim_io)
  flocsim_add_tests(io flocsim_io)
endif()
if(TARGET flocsim)
  flocsim_add_tests(app flocsim_io)
  add_dependencies(cli_test flocsim)  # run the binary
  add_dependencies(fig3_regression_test flocsim)
  add_dependencies(floc_views_cli_test flocsim)
endif()
if(TARGET flocsim_render)
  flocsim_add_tests(render flocsim_render)
  flocsim_add_tests(views flocsim_render flocsim_core)  # floc geometry drawn
endif()

# `flocsim report` in headless Chromium (tests/report/report_browser_test.py); skipped, saying
# so, where Chromium is not installed.
if(TARGET flocsim AND TARGET flocsim_render)
  add_test(NAME report_in_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/report_browser_test.py
                   $<TARGET_FILE:flocsim> ${CMAKE_CURRENT_SOURCE_DIR}/data/metrics/small_run.h5
                   ${PROJECT_BINARY_DIR}/report_browser_test)
  set_tests_properties(report_in_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS app)
endif()
