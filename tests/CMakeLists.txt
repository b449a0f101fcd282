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
  flocsim_add_tests(analysis flocsim_analysis)
endif()
if(TARGET flocsim)
  flocsim_add_tests(app flocsim_analysis)
  add_dependencies(cli_test flocsim)  # run the binary
  add_dependencies(fig3_regression_test flocsim)
  add_dependencies(sweep_cli_test flocsim)
  add_dependencies(damaged_file_test flocsim)
  add_dependencies(floc_views_cli_test flocsim)
  add_dependencies(initial_configuration_cli_test flocsim)
  # The binary draws snapshots only where the renderer is built.
  if(TARGET flocsim_render)
    target_compile_definitions(cli_test PRIVATE FLOCSIM_HAVE_RENDER=1)
  endif()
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

# The acceptance records of bench/compare_engines.py stand for their trajectories
# (tests/workflow/acceptance_records_test.py).
if(TARGET flocsim)
  add_test(NAME acceptance_records_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/workflow/acceptance_records_test.py
                   $<TARGET_FILE:flocsim> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/acceptance_records_test)
  set_tests_properties(acceptance_records_test PROPERTIES LABELS workflow TIMEOUT 300)
endif()

# The claims of the Fig. 6 and 7 studies on planted results with known answers.
add_test(NAME study_claims_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/workflow/study_claims_test.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(study_claims_test PROPERTIES LABELS workflow TIMEOUT 120)

# Sweeps through Snakemake (workflow/): the CI sweep on 2 local cores, killed half-way and
# resumed; a sweep stopped by SIGTERM, whose runs checkpoint; a threshold search; the same sweep through a one-node Slurm cluster (skipped, saying
# why, where Slurm cannot start); CI-sized Fig. 6 and Fig. 7(a) studies through their gallery plots. One at a
# time: each keeps 2 cores busy.
if(TARGET flocsim)
  foreach(case sweep stop_sweep search slurm_sweep failed_sweep study_plots)
    add_test(NAME ${case}_test
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/${case}_test.sh
                     $<TARGET_FILE:flocsim> ${PROJECT_BINARY_DIR}/${case}_test)
    set_tests_properties(${case}_test PROPERTIES LABELS workflow TIMEOUT 600 SKIP_RETURN_CODE 77
                                                  RESOURCE_LOCK sweep_cores)
  endforeach()
endif()

# MDAnalysis reads a fresh trajectory: frames, positions and minimum-image distances through the
# file's sheared box equal flocsim's (tests/io/mdanalysis_check.py, Debian's python3-mdanalysis).
if(TARGET flocsim)
  add_executable(le_pairs io/le_pairs.cpp)
  target_link_libraries(le_pairs PRIVATE flocsim_io flocsim_warnings)
  add_test(NAME mdanalysis_reads_trajectory
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/io/mdanalysis_check.py
                   $<TARGET_FILE:flocsim> $<TARGET_FILE:le_pairs>
                   ${PROJECT_SOURCE_DIR}/scenes/quick.toml)
  set_tests_properties(mdanalysis_reads_trajectory PROPERTIES LABELS io TIMEOUT 300)
endif()
