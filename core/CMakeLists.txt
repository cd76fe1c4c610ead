# mfcalib_core: geometry, camera models, point clouds, file formats, capture folders.
# Knows nothing about Embree, Ceres or the CLI. PCL and OIIO are private details of the readers;
# zlib checks PNG data before libpng sees it; TBB runs the capture checks over the cloud in parallel.
find_package(ZLIB REQUIRED)
file(GLOB_RECURSE MFCALIB_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mfcalib_core STATIC ${MFCALIB_CORE_SOURCES})
add_library(mfcalib::core ALIAS mfcalib_core)
target_include_directories(mfcalib_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(mfcalib_core PUBLIC MFCALIB_VERSION="${PROJECT_VERSION}")
target_link_libraries(mfcalib_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO ZLIB::ZLIB TBB::tbb ${PCL_LIBRARIES})
target_include_directories(mfcalib_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
mfcalib_set_warnings(mfcalib_core)
