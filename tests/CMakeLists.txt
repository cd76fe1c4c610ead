include(GoogleTest)
# One executable per test file: tests/<area>/test_<stage>.cpp.
# Tests that need the shared real captures find them through MFCALIB_SHARED_DIR and skip when absent.
set(MFCALIB_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding shared/data/real")

# GoogleTest's main, then the process's temporary folders removed (support/test_main.cpp).
add_library(mfcalib_test_main STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/support/process_temp.cpp)
target_include_directories(mfcalib_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mfcalib_test_main PUBLIC GTest::gtest)
mfcalib_set_warnings(mfcalib_test_main)

function(mfcalib_add_tests area)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${area}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest mfcalib_test_main)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      MFCALIB_SHARED_DIR="${MFCALIB_SHARED_DIR}"
      MFCALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      MFCALIB_BINARY="$<TARGET_FILE:mfcalib>")
    mfcalib_set_warnings(${target})
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
  endforeach()
endfunction()

mfcalib_add_tests(core mfcalib::core ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp)
if(TARGET mfcalib_sim)
  mfcalib_add_tests(sim mfcalib::sim)
endif()
if(TARGET mfcalib_calib)
  mfcalib_add_tests(calib mfcalib::calib ${OpenCV_LIBS})
endif()
if(TARGET mfcalib_sim AND TARGET mfcalib_calib)
  mfcalib_add_tests(validate mfcalib::validate mfcalib::sim mfcalib::calib TBB::tbb)
  # Bad-input corpus, determinism, hopeless cases, atomic outputs (docs/reliability.md).
  mfcalib_add_tests(hardening mfcalib::sim mfcalib::calib TBB::tbb ${OpenCV_LIBS})
endif()
if(TARGET mfcalib_benchmark)
  # `mfcalib bench` in a small configuration: its figures exist and are sane, never a time bound.
  mfcalib_add_tests(bench mfcalib::core nlohmann_json::nlohmann_json)
  # bench_edge_bias (a stand-alone diagnostic) checked on a thin-beam capture whose edges it must
  # find unbiased.
  if(TARGET bench_edge_bias AND TARGET bench_test_edge_bias)
    target_compile_definitions(bench_test_edge_bias PRIVATE MFCALIB_BENCH_EDGE_BIAS="$<TARGET_FILE:bench_edge_bias>")
    add_dependencies(bench_test_edge_bias bench_edge_bias)
  endif()
endif()

# Bags written by the tests themselves (docs/ros-bags.md). ROS 1 bags are written with
# rosbag_storage and Debian's generated sensor_msgs types (libsensor-msgs-dev).
if(TARGET mfcalib_import AND TARGET mfcalib_sim AND TARGET mfcalib_calib)
  set(MFCALIB_IMPORT_TEST_LIBS mfcalib::import mfcalib::sim mfcalib::calib ${OpenCV_LIBS})
  find_path(MFCALIB_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/PointCloud2.h)
  if(TARGET mfcalib::rosbag_storage AND MFCALIB_SENSOR_MSGS_INCLUDE_DIR)
    add_library(mfcalib_test_rosbag INTERFACE)
    target_link_libraries(mfcalib_test_rosbag INTERFACE mfcalib::rosbag_storage)
    target_compile_definitions(mfcalib_test_rosbag INTERFACE MFCALIB_HAVE_ROSBAG=1)
    list(APPEND MFCALIB_IMPORT_TEST_LIBS mfcalib_test_rosbag)
  else()
    message(STATUS "ROS 1 bag tests off (librosbag-storage-dev and libsensor-msgs-dev are needed)")
  endif()
  mfcalib_add_tests(import ${MFCALIB_IMPORT_TEST_LIBS})
endif()

# Python: tests/python/test_*.py through Debian's python3-pytest, against build/python (the module
# and the plotter). test_plots.py needs only matplotlib; the others the compiled module.
if(Python3_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE MFCALIB_PYTEST_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
  if(MFCALIB_PYTEST_MISSING)
    message(STATUS "Python tests off: ${Python3_EXECUTABLE} has no pytest (python3-pytest)")
  else()
    file(GLOB MFCALIB_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
    foreach(t ${MFCALIB_PYTHON_TESTS})
      get_filename_component(name ${t} NAME_WE)
      if(NOT name STREQUAL "test_plots" AND NOT TARGET _mfcalib)
        continue()
      endif()
      # --basetemp: the captures the tests simulate stay in the build folder, cleared on every run.
      add_test(NAME python_${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
               --basetemp=${CMAKE_BINARY_DIR}/pytest-${name} ${t})
      set_tests_properties(python_${name} PROPERTIES LABELS python ENVIRONMENT
        "PYTHONPATH=${MFCALIB_PYTHON_BUILD_DIR};MFCALIB_SOURCE_DIR=${PROJECT_SOURCE_DIR};MFCALIB_BINARY=$<TARGET_FILE:mfcalib>")
    endforeach()
  endif()
endif()

# The Slurm job array, really run (scripts/slurm-validate.sh): a single-node Slurm in a temporary
# folder, `validate --shard i/3` as an array, `merge` after it, the merged report compared with a
# single-process run. A small plan (3 starts, 2 s of Avia at 640 x 512).
find_program(MFCALIB_SBATCH sbatch)
find_program(MFCALIB_SLURMD slurmd PATHS /usr/sbin)
find_program(MFCALIB_MUNGED munged PATHS /usr/sbin)
if(TARGET mfcalib_validate AND MFCALIB_SBATCH AND MFCALIB_SLURMD AND MFCALIB_MUNGED)
  add_test(NAME slurm_validate COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm-validate.sh
           --mfcalib $<TARGET_FILE:mfcalib> --shards 3 --
           office --trials 3 --time 2 --sub-rays 4 --edge-sub-rays 0 --width 640 --height 512 --spp 1)
  set_tests_properties(slurm_validate PROPERTIES LABELS slurm TIMEOUT 900)
else()
  message(STATUS "Slurm test off (slurm-wlm and munge are needed)")
endif()
