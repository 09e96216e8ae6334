# The front end (issue 17): CAN and fixes in time order -> odometry nodes and
# edges, gated fixes, the online start, the initial guess and its anchors,
# the UTM zone choice, the pseudorange FDE. Every back end consumes what it
# emits (lib/pipeline).
file(GLOB PGLOC_FRONTEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_frontend ${PGLOC_FRONTEND_SOURCES})
target_link_libraries(pgloc_frontend PUBLIC pgloc_common pgloc_core pgloc_geo
  pgloc_gnss pgloc_graph pgloc_odometry glog::glog)
