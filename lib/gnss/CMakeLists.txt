# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_GNSS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_gnss ${PGLOC_GNSS_SOURCES})
target_link_libraries(pgloc_gnss PUBLIC pgloc_common pgloc_geo pgloc_core)
