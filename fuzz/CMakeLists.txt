# libFuzzer targets, one per reader of untrusted files (MFCALIB_FUZZ=ON, clang). scripts/fuzz.sh
# builds them, makes the seed corpora with fuzz_make_seeds and runs each target for a given time.
set(MFCALIB_FUZZ_CORE_TARGETS fuzz_pcd fuzz_ply fuzz_kitti_bin fuzz_camera fuzz_extrinsic fuzz_manifest
  fuzz_text_limits)
foreach(name ${MFCALIB_FUZZ_CORE_TARGETS})
  add_executable(${name} ${name}.cpp)
  # yaml-cpp and nlohmann::json: the structure-aware mutator (structure_mutator.hpp) parses inputs.
  target_link_libraries(${name} PRIVATE mfcalib::core yaml-cpp nlohmann_json::nlohmann_json)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  mfcalib_set_warnings(${name})
endforeach()

if(TARGET mfcalib_sim)
  add_executable(fuzz_gltf fuzz_gltf.cpp)
  target_link_libraries(fuzz_gltf PRIVATE mfcalib::sim yaml-cpp nlohmann_json::nlohmann_json)
  target_link_options(fuzz_gltf PRIVATE -fsanitize=fuzzer)
  mfcalib_set_warnings(fuzz_gltf)

  # The rig reader is internal to the scene loader: its header comes from sim/src.
  add_executable(fuzz_rig fuzz_rig.cpp)
  target_link_libraries(fuzz_rig PRIVATE mfcalib::sim yaml-cpp nlohmann_json::nlohmann_json embree)
  target_include_directories(fuzz_rig PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
  target_link_options(fuzz_rig PRIVATE -fsanitize=fuzzer)
  mfcalib_set_warnings(fuzz_rig)

  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE mfcalib::sim)
  mfcalib_set_warnings(fuzz_make_seeds)
endif()
