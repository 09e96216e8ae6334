# Trajectories for other tools (TUM, KITTI, GeoJSON, KML) and the g2o graph
# format.
file(GLOB PGLOC_IO_EXPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_io_export ${PGLOC_IO_EXPORT_SOURCES})
target_link_libraries(pgloc_io_export PUBLIC pgloc_common pgloc_geo pgloc_graph
  pgloc_io_text)
# GeoJSON (trajectory_writers.cc).
target_link_libraries(pgloc_io_export PRIVATE nlohmann_json::nlohmann_json)
