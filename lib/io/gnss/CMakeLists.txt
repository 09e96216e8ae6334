# GNSS receiver logs: NMEA 0183, gpsd JSON, RTKLIB .pos, smartLoc, and the
# per-receiver quirks their readers apply.
file(GLOB PGLOC_IO_GNSS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(pgloc_io_gnss ${PGLOC_IO_GNSS_SOURCES})
target_link_libraries(pgloc_io_gnss PUBLIC pgloc_common pgloc_core pgloc_geo
  pgloc_io_text)
# gpsd_reader.cc parses gpsd's JSON lines.
target_link_libraries(pgloc_io_gnss PRIVATE nlohmann_json::nlohmann_json)
