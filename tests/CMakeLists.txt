# Tests mirror lib/: tests/<module>/<name>_test.cc becomes one executable
# <module>_<name>_test linked against that module (and the extra libraries
# named below). Globbed so tests can be added without editing this file.
include(GoogleTest)
# Helpers shared by the tests (temp folders, byte-exact files, peak RSS):
# tests/support/test_support.h, linked into every test executable.
add_library(pgloc_test_support STATIC support/test_support.cc)
target_include_directories(pgloc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pgloc_test_support PUBLIC GTest::gtest)
function(pgloc_module_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  foreach(src ${srcs})
    get_filename_component(stem ${src} NAME_WE)
    set(target ${module}_${stem})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${ARGN} pgloc_test_support
                          GTest::gtest_main)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      PGLOC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
      PGLOC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

pgloc_module_tests(common pgloc_common)
pgloc_module_tests(geo pgloc_geo)
pgloc_module_tests(io pgloc_io)
pgloc_module_tests(odometry pgloc_odometry)
pgloc_module_tests(gnss pgloc_gnss pgloc_io)
pgloc_module_tests(graph pgloc_graph)
pgloc_module_tests(solve pgloc_solve)
pgloc_module_tests(eval pgloc_eval)
pgloc_module_tests(report pgloc_report)
pgloc_module_tests(sim pgloc_sim pgloc_io pgloc_eval)
pgloc_module_tests(vo pgloc_vo pgloc_io pgloc_sim)
pgloc_module_tests(filter pgloc_filter)
pgloc_module_tests(pipeline pgloc_pipeline)

# scripts/plot: PNGs from run and sweep folders (skips without matplotlib).
add_test(NAME scripts_plot_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/plot_test.sh)
set_tests_properties(scripts_plot_test PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:"
                     TIMEOUT 300)

# evo commands of docs/formats.md on a run folder (skips without evo).
add_test(NAME scripts_evo_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/evo_test.sh
                 $<TARGET_FILE:pgloc> ${PROJECT_SOURCE_DIR}/docs/formats.md)
set_tests_properties(scripts_evo_test PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:"
                     TIMEOUT 120)

# SIGINT/SIGTERM/SIGKILL during run, eval and sweep, and two commands on one
# folder (issue 6; issue 16 items 2, 3, 8).
add_test(NAME scripts_interrupt_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/interrupt_test.sh
                 $<TARGET_FILE:pgloc>)
set_tests_properties(scripts_interrupt_test PROPERTIES TIMEOUT 120)

# Issue 16 (items 1, 5, 6): unprojectable points, wild truth and time rows
# are bad rows in `pgloc run`, batch and --stream; no temp files left.
add_test(NAME scripts_projection_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/projection_test.sh
                 $<TARGET_FILE:pgloc>)
set_tests_properties(scripts_projection_test PROPERTIES TIMEOUT 120)
# The command line: help, --version, did-you-mean, ranges (issue 16).
add_test(NAME scripts_cli_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/cli_test.sh
                 $<TARGET_FILE:pgloc> ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts_cli_test PROPERTIES TIMEOUT 60)
