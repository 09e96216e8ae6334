# CSV tables, column maps, number formatting, YAML, atomic file writes and
# the bad-row policy: what every reader and writer is built on.
file(GLOB PGLOC_IO_TEXT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_io_text ${PGLOC_IO_TEXT_SOURCES})
target_link_libraries(pgloc_io_text PUBLIC pgloc_common pgloc_core)
target_link_libraries(pgloc_io_text PRIVATE yaml-cpp)
