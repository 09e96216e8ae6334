# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_GRAPH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_graph ${PGLOC_GRAPH_SOURCES})
target_link_libraries(pgloc_graph PUBLIC pgloc_common pgloc_core pgloc_geo pgloc_gnss)
