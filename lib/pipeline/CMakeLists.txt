# The run-level glue: one drive through front end, graph model, solver and
# evaluation (batch and streamed), and the run folder it writes. Commands
# (lib/commands) call these.
file(GLOB PGLOC_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_pipeline ${PGLOC_PIPELINE_SOURCES})
target_link_libraries(pgloc_pipeline PUBLIC pgloc_common pgloc_core pgloc_eval
  pgloc_filter pgloc_frontend pgloc_geo pgloc_gnss pgloc_graph pgloc_io_text pgloc_io_gnss
  pgloc_io_drive pgloc_io_export pgloc_odometry pgloc_report pgloc_sim
  pgloc_solve)
