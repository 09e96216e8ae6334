add_library(pgloc_geo utm.cc ecef.cc)
target_link_libraries(pgloc_geo PUBLIC pgloc_common PRIVATE GeographicLib::GeographicLib)
