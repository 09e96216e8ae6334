# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_eval ${PGLOC_EVAL_SOURCES})
target_link_libraries(pgloc_eval PUBLIC pgloc_common pgloc_geo pgloc_core)
