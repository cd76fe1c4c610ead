# mfcalib_calib: the MFCalib pipeline (LiDAR edges, image edges, beam model, matching, Ceres on SE(3)).
file(GLOB_RECURSE MFCALIB_CALIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mfcalib_calib STATIC ${MFCALIB_CALIB_SOURCES})
add_library(mfcalib::calib ALIAS mfcalib_calib)
target_include_directories(mfcalib_calib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mfcalib_calib
  PUBLIC mfcalib::core
  PRIVATE Ceres::ceres ${OpenCV_LIBS} ${PCL_LIBRARIES} TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(mfcalib_calib SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
mfcalib_set_warnings(mfcalib_calib)
# yaml-cpp: the calibrator's --config files (src/io/calibrator_config.cpp).
target_link_libraries(mfcalib_calib PRIVATE yaml-cpp)
