# The domain model every module shares: a drive's samples (CAN, GNSS fixes,
# pseudoranges, truth, VO motions) and a stereo sequence's description.
# Below io, so the algorithms do not depend on the readers for their types.
file(GLOB PGLOC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_core ${PGLOC_CORE_SOURCES})
target_link_libraries(pgloc_core PUBLIC Eigen3::Eigen)
# Headers are included as "core/drive.h": core is a base module like common.
target_include_directories(pgloc_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
