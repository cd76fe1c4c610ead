# mfcalib_sim: glTF scenes, Embree ray casting, Livox/spinning LiDAR with a divergent beam, camera rendering.
# Debian ships tinygltf as a shared library (target TinyGLTF::TinyGLTF, stb_image inside).
find_package(TinyGLTF REQUIRED)
file(GLOB_RECURSE MFCALIB_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mfcalib_sim STATIC ${MFCALIB_SIM_SOURCES})
add_library(mfcalib::sim ALIAS mfcalib_sim)
target_include_directories(mfcalib_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mfcalib_sim
  PUBLIC mfcalib::core
  PRIVATE embree TBB::tbb nlohmann_json::nlohmann_json yaml-cpp
          TinyGLTF::TinyGLTF)
mfcalib_set_warnings(mfcalib_sim)
