# The sub-commands behind the pgloc binary as library calls (run, eval,
# compare, sweep, merge, regress, bench, vo) and the command-line value
# parsing they share (cli.h): options structs in, files and a result out.
# The app only turns flags into these structs and picks the exit code.
file(GLOB PGLOC_COMMANDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_commands ${PGLOC_COMMANDS_SOURCES})
target_link_libraries(pgloc_commands PUBLIC pgloc_pipeline pgloc_common
  pgloc_core pgloc_eval pgloc_filter pgloc_io_text pgloc_io_stereo
  pgloc_io_drive pgloc_odometry pgloc_report pgloc_sim pgloc_vo)
# bench.cc times the stereo renderer and VO on cv::Mat frames.
target_link_libraries(pgloc_commands PRIVATE OpenCV::pgloc)
# manifest.cc reads drive manifests (data/*.yaml).
target_link_libraries(pgloc_commands PRIVATE yaml-cpp)
