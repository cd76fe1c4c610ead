# mfcalib_validate: the validation suite (scenes x seeds x configurations -> sim -> calib -> tables,
# plots, report). The only library where the simulator and the calibrator meet.
if(TARGET mfcalib_sim AND TARGET mfcalib_calib)
  file(GLOB MFCALIB_VALIDATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validate/*.cpp)
  add_library(mfcalib_validate STATIC ${MFCALIB_VALIDATE_SOURCES})
  add_library(mfcalib::validate ALIAS mfcalib_validate)
  target_include_directories(mfcalib_validate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mfcalib_validate
    PUBLIC mfcalib::core mfcalib::sim mfcalib::calib
    PRIVATE ${OpenCV_LIBS} TBB::tbb nlohmann_json::nlohmann_json yaml-cpp)
  target_include_directories(mfcalib_validate SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  # The report's figures: matplotlib through the Python package's plotter (validate/figures.hpp).
  set(MFCALIB_PLOTTER_PYTHON "${Python3_EXECUTABLE}")
  if(NOT MFCALIB_PLOTTER_PYTHON)
    set(MFCALIB_PLOTTER_PYTHON python3)
  endif()
  target_compile_definitions(mfcalib_validate PRIVATE
    MFCALIB_PYTHON_EXECUTABLE="${MFCALIB_PLOTTER_PYTHON}"
    MFCALIB_PLOTTER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/python/mfcalib/plots.py")
  mfcalib_set_warnings(mfcalib_validate)
endif()

# mfcalib_benchmark: `mfcalib bench` (the simulator against Embree alone, the calibrator by stage).
# Its sources are tools/bench/*.cpp except the stand-alone bench_*.cpp executables below.
if(TARGET mfcalib_sim AND TARGET mfcalib_calib)
  file(GLOB MFCALIB_BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  list(FILTER MFCALIB_BENCHMARK_SOURCES EXCLUDE REGEX "/bench_[^/]*\\.cpp$")
  add_library(mfcalib_benchmark STATIC ${MFCALIB_BENCHMARK_SOURCES})
  add_library(mfcalib::benchmark ALIAS mfcalib_benchmark)
  target_include_directories(mfcalib_benchmark PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mfcalib_benchmark
    PUBLIC mfcalib::core mfcalib::sim mfcalib::calib
    PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
  mfcalib_set_warnings(mfcalib_benchmark)
endif()

# mfcalib_import: ROS 1 and ROS 2 bags to capture folders (`mfcalib import`, docs/ros-bags.md).
find_package(SQLite3)
if(SQLite3_FOUND)
  include(MfcalibRosbag)
  file(GLOB MFCALIB_IMPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/import/*.cpp)
  if(NOT TARGET mfcalib::rosbag_storage)
    list(FILTER MFCALIB_IMPORT_SOURCES EXCLUDE REGEX "ros1_check\\.cpp$")
  endif()
  add_library(mfcalib_import STATIC ${MFCALIB_IMPORT_SOURCES})
  add_library(mfcalib::import ALIAS mfcalib_import)
  target_include_directories(mfcalib_import PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mfcalib_import
    PUBLIC mfcalib::core SQLite::SQLite3
    PRIVATE opencv_core opencv_imgproc nlohmann_json::nlohmann_json yaml-cpp)
  target_include_directories(mfcalib_import SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  if(TARGET mfcalib::rosbag_storage)
    target_link_libraries(mfcalib_import PRIVATE mfcalib::rosbag_storage)
    target_compile_definitions(mfcalib_import PRIVATE MFCALIB_HAVE_ROSBAG=1)
  endif()
  mfcalib_set_warnings(mfcalib_import)
else()
  message(STATUS "libsqlite3-dev not found: no `mfcalib import`")
endif()

# One executable, one file per subcommand (cmd_*.cpp registers itself). No algorithm lives here.
file(GLOB MFCALIB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mfcalib/*.cpp)
add_executable(mfcalib ${MFCALIB_CLI_SOURCES})
target_link_libraries(mfcalib PRIVATE mfcalib::core CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET mfcalib_sim)
  target_link_libraries(mfcalib PRIVATE mfcalib::sim)
  target_compile_definitions(mfcalib PRIVATE MFCALIB_HAVE_SIM=1)
endif()
if(TARGET mfcalib_calib)
  target_link_libraries(mfcalib PRIVATE mfcalib::calib)
  target_compile_definitions(mfcalib PRIVATE MFCALIB_HAVE_CALIB=1)
endif()
if(TARGET mfcalib_validate)
  target_link_libraries(mfcalib PRIVATE mfcalib::validate)
endif()
if(TARGET mfcalib_benchmark)
  target_link_libraries(mfcalib PRIVATE mfcalib::benchmark TBB::tbb)
endif()
if(TARGET mfcalib_import)
  target_link_libraries(mfcalib PRIVATE mfcalib::import)
  target_compile_definitions(mfcalib PRIVATE MFCALIB_HAVE_IMPORT=1)
endif()
# Where the bundled scenes are found by default (overridable with --scenes-dir or MFCALIB_SCENES_DIR).
target_compile_definitions(mfcalib PRIVATE MFCALIB_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
mfcalib_set_warnings(mfcalib)

# Benchmarks: tools/bench/bench_<name>.cpp, one executable each (not run by ctest; figures go to docs/).
file(GLOB MFCALIB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
foreach(src ${MFCALIB_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "bench_pulse_sweep" AND NOT TARGET mfcalib_validate)
    continue()  # needs the simulator and the calibrator
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mfcalib::core)
  if(TARGET mfcalib_sim)
    target_link_libraries(${name} PRIVATE mfcalib::sim embree TBB::tbb)
  endif()
  if(TARGET mfcalib_calib)
    target_link_libraries(${name} PRIVATE mfcalib::calib)
  endif()
  if(name STREQUAL "bench_pulse_sweep")
    target_link_libraries(${name} PRIVATE mfcalib::validate)  # the beam study's footprint surfaces
  endif()
  mfcalib_set_warnings(${name})
endforeach()

# The Python package (module and plotter): tools/python.
add_subdirectory(python)
