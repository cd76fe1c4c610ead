# mfcalib_validate: the validation suite (scenes x seeds x configurations -> sim -> calib -> tables,
# plots, report). The only library where the simulator and the calibrator meet.
file(GLOB MFCALIB_VALIDATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validate/*.cpp)
add_library(mfcalib_validate STATIC ${MFCALIB_VALIDATE_SOURCES})
add_library(mfcalib::validate ALIAS mfcalib_validate)
target_include_directories(mfcalib_validate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mfcalib_validate
  PUBLIC mfcalib::core
  PRIVATE ${OpenCV_LIBS} TBB::tbb nlohmann_json::nlohmann_json yaml-cpp)
target_include_directories(mfcalib_validate SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(TARGET mfcalib_sim AND TARGET mfcalib_calib)
  target_link_libraries(mfcalib_validate PUBLIC mfcalib::sim mfcalib::calib)
  target_compile_definitions(mfcalib_validate PUBLIC MFCALIB_HAVE_SIM=1 MFCALIB_HAVE_CALIB=1)
endif()
mfcalib_set_warnings(mfcalib_validate)

# One executable, one file per subcommand (cmd_*.cpp registers itself). No algorithm lives here.
file(GLOB MFCALIB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mfcalib/*.cpp)
add_executable(mfcalib ${MFCALIB_CLI_SOURCES})
target_link_libraries(mfcalib PRIVATE mfcalib::core mfcalib::validate CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET mfcalib_sim)
  target_link_libraries(mfcalib PRIVATE mfcalib::sim)
  target_compile_definitions(mfcalib PRIVATE MFCALIB_HAVE_SIM=1)
endif()
if(TARGET mfcalib_calib)
  target_link_libraries(mfcalib PRIVATE mfcalib::calib)
  target_compile_definitions(mfcalib PRIVATE MFCALIB_HAVE_CALIB=1)
endif()
mfcalib_set_warnings(mfcalib)

# Benchmarks: tools/bench/bench_<name>.cpp, one executable each (not run by ctest; figures go to docs/).
file(GLOB MFCALIB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
foreach(src ${MFCALIB_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mfcalib::core)
  if(TARGET mfcalib_sim)
    target_link_libraries(${name} PRIVATE mfcalib::sim embree TBB::tbb)
  endif()
  if(TARGET mfcalib_calib)
    target_link_libraries(${name} PRIVATE mfcalib::calib)
  endif()
  mfcalib_set_warnings(${name})
endforeach()
