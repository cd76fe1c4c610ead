# mfcalib_core: geometry, camera models, point clouds, file formats, capture folders.
# Knows nothing about Embree, Ceres or the CLI. PCL is a private detail of the readers; zlib checks
# and inflates PNG data; TBB runs the capture checks over the cloud in parallel. OpenImageIO and
# OpenCV's imgcodecs live in the module mfcalib_codecs, loaded on first use (src/image/codecs_api.hpp).
find_package(ZLIB REQUIRED)
add_library(mfcalib_codecs MODULE ${CMAKE_CURRENT_SOURCE_DIR}/codecs/codecs_module.cpp)
target_include_directories(mfcalib_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(mfcalib_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mfcalib_codecs PRIVATE OpenImageIO::OpenImageIO opencv_core opencv_imgcodecs)
set_target_properties(mfcalib_codecs PROPERTIES PREFIX "lib" OUTPUT_NAME mfcalib_codecs
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib CXX_VISIBILITY_PRESET hidden)
mfcalib_set_warnings(mfcalib_codecs)
file(GLOB_RECURSE MFCALIB_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mfcalib_core STATIC ${MFCALIB_CORE_SOURCES})
add_library(mfcalib::core ALIAS mfcalib_core)
target_include_directories(mfcalib_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(mfcalib_core PUBLIC MFCALIB_VERSION="${PROJECT_VERSION}")
target_compile_definitions(mfcalib_core PRIVATE MFCALIB_CODECS_MODULE_PATH="$<TARGET_FILE:mfcalib_codecs>")
add_dependencies(mfcalib_core mfcalib_codecs)  # whatever links core finds the module built
target_link_libraries(mfcalib_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json ZLIB::ZLIB TBB::tbb ${PCL_LIBRARIES} ${CMAKE_DL_LIBS})
target_include_directories(mfcalib_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
mfcalib_set_warnings(mfcalib_core)
