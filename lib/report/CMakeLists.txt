# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_report ${PGLOC_REPORT_SOURCES})
target_link_libraries(pgloc_report PUBLIC pgloc_common pgloc_eval pgloc_io_text
  nlohmann_json::nlohmann_json)
