# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_SOLVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_solve ${PGLOC_SOLVE_SOURCES})
target_link_libraries(pgloc_solve PUBLIC pgloc_graph Ceres::ceres)
