# The run-level glue: one drive through front end, graph model, solver and
# evaluation. Apps call these; nothing below depends on it.
file(GLOB PGLOC_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_pipeline ${PGLOC_PIPELINE_SOURCES})
target_link_libraries(pgloc_pipeline PRIVATE yaml-cpp)
target_link_libraries(pgloc_pipeline PUBLIC pgloc_io pgloc_odometry pgloc_gnss
  pgloc_graph pgloc_solve pgloc_filter pgloc_eval pgloc_report pgloc_sim
  pgloc_vo)
