# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_ODOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_odometry ${PGLOC_ODOMETRY_SOURCES})
target_link_libraries(pgloc_odometry PUBLIC pgloc_common pgloc_core)
