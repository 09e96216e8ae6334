# Stereo visual odometry (OpenCV; the motion estimate is RANSAC with its own
# Gauss-Newton on the reprojection error, no Ceres). Sources are globbed so
# that files can be added without touching this file.
file(GLOB PGLOC_VO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_vo ${PGLOC_VO_SOURCES})
target_link_libraries(pgloc_vo PUBLIC pgloc_common pgloc_core pgloc_io_text
                      pgloc_io_stereo OpenCV::pgloc Threads::Threads)
