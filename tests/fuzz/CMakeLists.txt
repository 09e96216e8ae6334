# libFuzzer targets (configure with -DPGLOC_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++).
#
# One target per reader, plus run_fuzz for the whole `pgloc run`: tests/fuzz/<reader>_fuzz.cc becomes the executable
# <reader>_fuzz, its seed corpus is tests/fuzz/corpus/<reader>_fuzz/ and its
# optional libFuzzer dictionary tests/fuzz/<reader>_fuzz.dict. scripts/fuzz
# builds them in the instrumented build (build-san/) and runs each for a bounded time on a copy of its
# corpus.
#
# The fuzz targets are built with -fsanitize=fuzzer,address,undefined, and so
# are the libraries under test (pgloc_common, pgloc_geo, pgloc_core and the
# io sub-libraries pgloc_io_*: compiled
# with the sanitizers and libFuzzer's coverage instrumentation), so that a bug
# inside a reader is both found and reported. Anything else linking these
# libraries in the same build tree gets the sanitizer runtime through their
# INTERFACE link options; use a separate build folder for fuzzing.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "PGLOC_FUZZ=ON needs clang++ (libFuzzer); configure with "
    "-DCMAKE_CXX_COMPILER=clang++ (or run scripts/fuzz)")
endif()

set(PGLOC_FUZZ_SANITIZERS "address,undefined" CACHE STRING
    "Sanitizers (-fsanitize=...) for the fuzz targets and the readers")
set(pgloc_fuzz_flags
    -fsanitize=${PGLOC_FUZZ_SANITIZERS}
    -fno-sanitize-recover=all   # any UB aborts, so libFuzzer records it
    -fno-omit-frame-pointer)  # debug info: the build type's (line tables)

# run_fuzz drives the whole `pgloc run` (LoadDrive, RunDrive, the run
# folder), so the libraries on that path are instrumented too (pgloc_commands
# for `--mode ekf`'s RunEkfBaseline in commands/compare.cc); pgloc_sim and
# pgloc_vo (linked by pgloc_pipeline, not on the run path) are not.
set(pgloc_fuzzed_libs pgloc_common pgloc_geo pgloc_core pgloc_io_text
    pgloc_io_gnss pgloc_io_stereo pgloc_io_drive pgloc_io_export pgloc_graph
    pgloc_odometry pgloc_gnss pgloc_solve pgloc_filter pgloc_eval
    pgloc_report pgloc_pipeline pgloc_commands)
foreach(lib ${pgloc_fuzzed_libs})
  target_compile_options(${lib} PRIVATE ${pgloc_fuzz_flags}
                         -fsanitize=fuzzer-no-link)
  target_link_options(${lib} INTERFACE -fsanitize=${PGLOC_FUZZ_SANITIZERS})
endforeach()

file(GLOB pgloc_fuzz_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
set(PGLOC_FUZZ_TARGETS "")
foreach(src ${pgloc_fuzz_sources})
  get_filename_component(target ${src} NAME_WE)
  add_executable(${target} ${src})
  if(target STREQUAL "run_fuzz")
    target_link_libraries(${target} PRIVATE pgloc_pipeline)
  else()
    target_link_libraries(${target} PRIVATE pgloc_io)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE ${pgloc_fuzz_flags}
                         -fsanitize=fuzzer -Werror)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer
                      -fsanitize=${PGLOC_FUZZ_SANITIZERS})
  list(APPEND PGLOC_FUZZ_TARGETS ${target})
endforeach()

add_custom_target(pgloc_fuzz_targets DEPENDS ${PGLOC_FUZZ_TARGETS})
