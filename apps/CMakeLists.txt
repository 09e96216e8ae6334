# pgloc --version: the project() version and `git describe --always --dirty`
# at configure time ("unknown" outside a git checkout or without git).
set(PGLOC_GIT_DESCRIBE "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(
    COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    OUTPUT_VARIABLE pgloc_describe
    RESULT_VARIABLE pgloc_describe_result
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(pgloc_describe_result EQUAL 0 AND NOT pgloc_describe STREQUAL "")
    set(PGLOC_GIT_DESCRIBE "${pgloc_describe}")
  endif()
endif()

add_executable(pgloc pgloc/main.cc pgloc/cli_flags.cc)
target_link_libraries(pgloc PRIVATE pgloc_commands pgloc_pipeline pgloc_filter
  pgloc_gnss pgloc_graph pgloc_io_text pgloc_odometry pgloc_sim pgloc_solve
  gflags)
set_source_files_properties(pgloc/cli_flags.cc PROPERTIES COMPILE_DEFINITIONS
  "PGLOC_VERSION=\"${PROJECT_VERSION}\";PGLOC_GIT_DESCRIBE=\"${PGLOC_GIT_DESCRIBE}\"")
