# Reading and writing files, one sub-library per kind (see README, Layout):
#   io/text    CSV/YAML/number-format infrastructure, atomic writes, the
#              bad-row policy every reader applies
#   io/gnss    GNSS receiver logs: NMEA, gpsd JSON, RTKLIB .pos, smartLoc,
#              the receiver quirks
#   io/stereo  stereo sequences and their calibration files
#   io/drive   whole-drive formats: the pgloc folder (reader, writer),
#              KITTI raw, EuRoC/ASL
#   io/export  trajectories for other tools (TUM, KITTI, GeoJSON, KML), g2o
# Each folder is one library pgloc_io_<folder>; a library links the parts it
# includes (scripts/check-includes). Sources are globbed so that readers can
# be added without touching these files.
add_subdirectory(text)
add_subdirectory(gnss)
add_subdirectory(stereo)
add_subdirectory(drive)
add_subdirectory(export)

# All of io, for the app and for tests that read several formats; libraries
# under lib/ link the sub-libraries they include instead.
add_library(pgloc_io INTERFACE)
target_link_libraries(pgloc_io INTERFACE pgloc_io_text pgloc_io_gnss
  pgloc_io_stereo pgloc_io_drive pgloc_io_export)
