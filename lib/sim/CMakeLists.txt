# Sources are globbed so that files can be added without touching this file.
file(GLOB PGLOC_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_sim ${PGLOC_SIM_SOURCES})
target_link_libraries(pgloc_sim PUBLIC pgloc_common pgloc_core pgloc_geo
                      pgloc_io_text pgloc_io_stereo pgloc_io_drive pgloc_eval pgloc_gnss
                      OpenCV::pgloc glog::glog)
