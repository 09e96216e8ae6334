# Whole-drive formats: the pgloc v1 folder (reader and writer), KITTI raw,
# EuRoC/ASL.
file(GLOB PGLOC_IO_DRIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_io_drive ${PGLOC_IO_DRIVE_SOURCES})
target_link_libraries(pgloc_io_drive PUBLIC pgloc_common pgloc_core pgloc_geo
  pgloc_io_text pgloc_io_gnss pgloc_io_stereo)
