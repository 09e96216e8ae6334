# Sources are globbed so that readers can be added without touching this file.
file(GLOB PGLOC_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_io ${PGLOC_IO_SOURCES})
target_link_libraries(pgloc_io PUBLIC pgloc_common pgloc_core pgloc_geo pgloc_graph)
target_link_libraries(pgloc_io PRIVATE yaml-cpp)
# JSON writers (trajectory_writers.cc: GeoJSON).
target_link_libraries(pgloc_io PRIVATE nlohmann_json::nlohmann_json)
