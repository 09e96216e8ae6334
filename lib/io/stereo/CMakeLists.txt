# Stereo sequences on disk: the frame lists and the calibration files
# (calib.yaml and the foreign calibration formats it reads).
file(GLOB PGLOC_IO_STEREO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_io_stereo ${PGLOC_IO_STEREO_SOURCES})
target_link_libraries(pgloc_io_stereo PUBLIC pgloc_common pgloc_core
  pgloc_io_text)
