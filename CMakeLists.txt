cmake_minimum_required(VERSION 3.25)
project(mfcalib VERSION 0.1.0 LANGUAGES C CXX)  # C: for FindMPI, which Debian's VTK needs

# Release by default: accuracy gates and benchmarks are meaningless in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MFCALIB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MFCALIB_BUILD_SIM "Build the simulator (Embree, OIIO, tinygltf)" ON)
option(MFCALIB_BUILD_CALIB "Build the calibrator (Ceres, OpenCV, PCL)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(MfcalibWarnings)
include(MfcalibSanitizers)  # MFCALIB_SANITIZE, MFCALIB_FUZZ

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's VTK (pulled in by PCL's io component) refers to MPI::MPI_C without finding it.
find_package(MPI COMPONENTS C)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree)
# OpenCV: Canny and KD-trees in calib/, and the reference for the camera-model tests.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

# Python: the mfcalib module (tools/python), the report's figures (matplotlib) and their tests.
# Debian's python3-* packages install for /usr/bin/python3, which a pyenv or venv python on PATH
# would not see: that one is taken unless Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter OPTIONAL_COMPONENTS Development.Module)

add_subdirectory(core)
if(MFCALIB_BUILD_SIM)
  find_package(embree 3 REQUIRED)
  add_subdirectory(sim)
endif()
if(MFCALIB_BUILD_CALIB)
  find_package(Ceres 2 REQUIRED)
  add_subdirectory(calib)
endif()
add_subdirectory(tools)

if(MFCALIB_FUZZ)
  add_subdirectory(fuzz)
endif()

if(MFCALIB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
