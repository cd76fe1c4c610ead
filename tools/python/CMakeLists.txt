# The `mfcalib` Python package: pure Python (mfcalib/*.py, among them the report's plotter) and the
# compiled module mfcalib/_mfcalib (pybind11, Debian's pybind11-dev). Both are assembled in
# build/python, importable with PYTHONPATH=build/python, and installed into
# <prefix>/lib/python3.X/dist-packages (on the path of Debian's /usr/bin/python3 for /usr/local).
set(MFCALIB_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "The importable package folder")
file(GLOB MFCALIB_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mfcalib/*.py)
foreach(f ${MFCALIB_PYTHON_SOURCES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${MFCALIB_PYTHON_BUILD_DIR}/mfcalib/${name} COPYONLY)
endforeach()
if(Python3_FOUND)
  set(MFCALIB_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
      CACHE STRING "Where `cmake --install` puts the mfcalib package, relative to the prefix")
  install(FILES ${MFCALIB_PYTHON_SOURCES} DESTINATION ${MFCALIB_PYTHON_INSTALL_DIR}/mfcalib)
endif()

set(PYBIND11_FINDPYTHON ON)  # use the Python3 found at the top (Debian's /usr/bin/python3)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT (pybind11_FOUND AND Python3_Development.Module_FOUND AND TARGET mfcalib_validate AND TARGET mfcalib_import))
  message(STATUS "Python module off (needs pybind11-dev, python3-dev, the simulator, the calibrator and the bag import)")
  return()
endif()
file(GLOB MFCALIB_PYBIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_mfcalib NO_EXTRAS ${MFCALIB_PYBIND_SOURCES})  # NO_EXTRAS: no LTO, a shorter link
target_link_libraries(_mfcalib PRIVATE mfcalib::validate mfcalib::import mfcalib::sim mfcalib::calib mfcalib::core
                      nlohmann_json::nlohmann_json)
target_compile_definitions(_mfcalib PRIVATE MFCALIB_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
set_target_properties(_mfcalib PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MFCALIB_PYTHON_BUILD_DIR}/mfcalib)
mfcalib_set_warnings(_mfcalib)
install(TARGETS _mfcalib LIBRARY DESTINATION ${MFCALIB_PYTHON_INSTALL_DIR}/mfcalib)
