# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_SOLVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/factors/*.cc)
add_library(pgloc_solve ${PGLOC_SOLVE_SOURCES})
target_link_libraries(pgloc_solve PUBLIC pgloc_common pgloc_graph pgloc_gnss
  Ceres::ceres)
# Gauss-Newton solves its normal equations with CHOLMOD directly.
find_library(PGLOC_CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(PGLOC_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
target_include_directories(pgloc_solve PRIVATE ${PGLOC_CHOLMOD_INCLUDE_DIR})
target_link_libraries(pgloc_solve PRIVATE ${PGLOC_CHOLMOD_LIBRARY})
