# Tests mirror lib/: tests/<module>/<name>_test.cc becomes one executable
# <module>_<name>_test linked against that module (and the extra libraries
# named below); a module in a sub-folder (lib/io/gnss) has its tests in the
# same sub-folder (tests/io/gnss/nmea_reader_test.cc -> io_gnss_nmea_reader_test).
# Globbed so tests can be added without editing this file.
include(GoogleTest)
# Helpers shared by the tests (temp folders, byte-exact files, peak RSS):
# tests/support/test_support.h, linked into every test executable.
add_library(pgloc_test_support STATIC support/test_support.cc)
target_include_directories(pgloc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pgloc_test_support PUBLIC GTest::gtest)
# PGLOC_TESTS_PER_MODULE=ON links one executable per module instead
# (<module>_tests, all of its *_test.cc): the same ctest test names, 19 links
# instead of 94. The instrumented CI build uses it, where every link of an
# ASan executable costs seconds (scripts/common.sh).
option(PGLOC_TESTS_PER_MODULE "one test executable per module" OFF)
function(pgloc_test_executable target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE ${libs} pgloc_test_support
                        GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    PGLOC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    PGLOC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
endfunction()
function(pgloc_module_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  string(REPLACE "/" "_" prefix ${module})
  set(libs ${ARGN})
  if(PGLOC_TESTS_PER_MODULE)
    if(srcs)
      pgloc_test_executable(${prefix}_tests ${srcs})
    endif()
    return()
  endif()
  foreach(src ${srcs})
    get_filename_component(stem ${src} NAME_WE)
    pgloc_test_executable(${prefix}_${stem} ${src})
  endforeach()
endfunction()

pgloc_module_tests(common pgloc_common)
pgloc_module_tests(geo pgloc_geo)
pgloc_module_tests(core pgloc_core)
pgloc_module_tests(io/text pgloc_io_text)
pgloc_module_tests(io/gnss pgloc_io_gnss)
pgloc_module_tests(io/stereo pgloc_io_stereo)
pgloc_module_tests(io/drive pgloc_io_drive)
pgloc_module_tests(io/export pgloc_io_export)
pgloc_module_tests(odometry pgloc_odometry)
pgloc_module_tests(gnss pgloc_gnss pgloc_io)
pgloc_module_tests(graph pgloc_graph)
pgloc_module_tests(solve pgloc_solve)
pgloc_module_tests(eval pgloc_eval)
pgloc_module_tests(report pgloc_report)
pgloc_module_tests(sim pgloc_sim pgloc_io pgloc_eval)
pgloc_module_tests(vo pgloc_vo pgloc_io pgloc_sim)
pgloc_module_tests(filter pgloc_filter)
# The front end's tests project fixes and simulate drives as a run does.
pgloc_module_tests(frontend pgloc_frontend pgloc_pipeline pgloc_sim)
# Some pipeline tests drive whole commands (run, eval) as a user would.
pgloc_module_tests(pipeline pgloc_pipeline pgloc_commands)
pgloc_module_tests(commands pgloc_commands)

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

# scripts/peer-librsf's scorer and runner on fixtures (issue 18, docs/librsf.md).
add_test(NAME scripts_peer_librsf_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/peer_librsf_test.sh
                 ${PROJECT_SOURCE_DIR}/scripts/peer-librsf)
set_tests_properties(scripts_peer_librsf_test PROPERTIES TIMEOUT 60)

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
# scripts/tight-sensitivity (issue 18's ninth attempt): its table and
# messages from a stand-in pgloc.
add_test(NAME scripts_tight_sensitivity_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tight_sensitivity_test.sh
                 ${PROJECT_SOURCE_DIR}/scripts/tight-sensitivity)
set_tests_properties(scripts_tight_sensitivity_test PROPERTIES TIMEOUT 60)
# scripts/odometry-error (issue 18's ninth attempt): a fixture's known
# distance error and the drift model's sigmas by hand, bad input.
add_test(NAME scripts_odometry_error_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/odometry_error_test.sh
                 ${PROJECT_SOURCE_DIR}/scripts/odometry-error)
set_tests_properties(scripts_odometry_error_test PROPERTIES TIMEOUT 60)
# The ranges of the five flags issue 18's second attempt added (help, exit 1).
add_test(NAME scripts_tight_flags_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tight_flags_test.sh
                 $<TARGET_FILE:pgloc>)
set_tests_properties(scripts_tight_flags_test PROPERTIES TIMEOUT 60)
# CMake links match the includes (issue 17, item 4): scripts/check-includes
# on the repository (--strict) and on small trees with each violation.
add_test(NAME scripts_check_includes_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_includes_test.sh
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts_check_includes_test PROPERTIES
                     SKIP_REGULAR_EXPRESSION "SKIP:" TIMEOUT 300)
# Scale-out on real engines (issue 20): scripts/sweep-{slurm,parallel}.sh and
# eval-{slurm,parallel}.sh fan a 16-configuration sweep and a 4-drive eval
# out over a single-node Slurm cluster brought up from Debian's slurm-wlm +
# munge (about 60 s here, plus the install where the packages are absent)
# and over GNU parallel (about 45 s); each merged result must equal the
# unsharded one. Label "scale": ctest -L scale runs just these.
add_test(NAME scripts_test_parallel
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test-parallel $<TARGET_FILE:pgloc>)
set_tests_properties(scripts_test_parallel PROPERTIES LABELS scale
                     SKIP_REGULAR_EXPRESSION "skipped" TIMEOUT 240)
add_test(NAME scripts_test_slurm
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test-slurm $<TARGET_FILE:pgloc>)
set_tests_properties(scripts_test_slurm PROPERTIES LABELS scale
                     SKIP_REGULAR_EXPRESSION "skipped" TIMEOUT 400)
# pgloc eval/sweep --manifest from the command line: exit codes, the failed
# entry named, the shipped data/*.yaml manifests (real.yaml on ../shared).
add_test(NAME scripts_manifest_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/manifest_test.sh
                 $<TARGET_FILE:pgloc> ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts_manifest_test PROPERTIES TIMEOUT 120)

# Issue 20: every accuracy figure of the README's cheap marked tables equals
# what pgloc gives now (timings: present); skips without ../shared.
add_test(NAME scripts_figures_check
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/figures --check
                 --pgloc $<TARGET_FILE:pgloc>)
set_tests_properties(scripts_figures_check PROPERTIES
                     SKIP_REGULAR_EXPRESSION "SKIP:" TIMEOUT 600)
# scripts/figures itself: hand edits on a temp copy fail --check, named.
add_test(NAME scripts_figures_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/figures_test.sh
                 $<TARGET_FILE:pgloc> ${PROJECT_SOURCE_DIR})
# (about 40 pgloc runs of 0.5-1 s; the timeouts allow a loaded machine)
set_tests_properties(scripts_figures_test PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:"
                     TIMEOUT 900)
# scripts/paper_tables.py: the issue-19 G1 experiments and 25 Hz budget
# tables on a fixture folder.
add_test(NAME scripts_paper_tables_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/paper_tables_test.sh)
set_tests_properties(scripts_paper_tables_test PROPERTIES
                     SKIP_REGULAR_EXPRESSION "SKIP:" TIMEOUT 60)

# The documentation tooling's tests (plots, the figures generator, the paper
# tables): label "docs". They run the pgloc binary dozens of times to test
# Python scripts, so the sanitized CI run leaves them out (scripts/test runs
# it with -LE 'scale|docs'); the plain ctest runs them.
set_property(TEST scripts_plot_test scripts_figures_check scripts_figures_test
             scripts_paper_tables_test APPEND PROPERTY LABELS docs)
