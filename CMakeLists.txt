cmake_minimum_required(VERSION 3.25)
project(pgloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PGLOC_WERROR "Treat warnings as errors" ON)
add_compile_options(-Wall -Wextra -Wpedantic)
# Bit-identical results across compilers and -march: no fused multiply-add
# contraction (the simulator and the regression gate rely on it).
add_compile_options(-ffp-contract=off)
if(PGLOC_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_library(GEOGRAPHICLIB_LIBRARY NAMES GeographicLib Geographic REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/UTMUPS.hpp REQUIRED)
add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
set_target_properties(GeographicLib::GeographicLib PROPERTIES
  IMPORTED_LOCATION "${GEOGRAPHICLIB_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${GEOGRAPHICLIB_INCLUDE_DIR}")

# OpenCV 4.6 from Debian's per-module packages (libopencv-*-dev), which ship
# no CMake config: find the headers and the modules lib/vo needs.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(PGLOC_OPENCV_LIBS)
foreach(m core imgproc imgcodecs features2d calib3d)
  find_library(OPENCV_${m}_LIBRARY NAMES opencv_${m} REQUIRED)
  list(APPEND PGLOC_OPENCV_LIBS ${OPENCV_${m}_LIBRARY})
endforeach()
add_library(OpenCV::pgloc INTERFACE IMPORTED)
set_target_properties(OpenCV::pgloc PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${OPENCV_INCLUDE_DIR}"
  INTERFACE_LINK_LIBRARIES "${PGLOC_OPENCV_LIBS}")
find_package(Threads REQUIRED)
# Packaged parsers instead of hand-written ones (issue 16): YAML (Kalibr
# camchains, OpenCV FileStorage), JSON (gpsd, metrics), the command line.
find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)

# Every module is one library; dependencies point down (see README, Layout).
add_subdirectory(lib/common)
add_subdirectory(lib/geo)
add_subdirectory(lib/core)
add_subdirectory(lib/io)
add_subdirectory(lib/odometry)
add_subdirectory(lib/gnss)
add_subdirectory(lib/graph)
add_subdirectory(lib/solve)
add_subdirectory(lib/eval)
add_subdirectory(lib/report)
add_subdirectory(lib/vo)
add_subdirectory(lib/sim)
add_subdirectory(lib/filter)
add_subdirectory(lib/frontend)
add_subdirectory(lib/pipeline)
add_subdirectory(lib/commands)
add_subdirectory(apps)

option(PGLOC_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(PGLOC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
