# Debian's librosbag-storage-dev (ROS 1 bag storage without ROS). Its CMake config pulls in ament's
# Python machinery through pluginlib, so the headers and libraries are found directly instead.
# Defines the imported target mfcalib::rosbag_storage when everything is there.
find_path(MFCALIB_ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(MFCALIB_ROSLZ4_INCLUDE_DIR roslz4/lz4s.h)
find_package(BZip2)
set(_mfcalib_rosbag_libs rosbag_storage roslz4 console_bridge roscpp_serialization rostime cpp_common boost_filesystem)
set(_mfcalib_rosbag_paths)
set(_mfcalib_rosbag_ok ${MFCALIB_ROSBAG_INCLUDE_DIR})
foreach(lib ${_mfcalib_rosbag_libs})
  find_library(MFCALIB_ROSBAG_LIB_${lib} ${lib})
  if(NOT MFCALIB_ROSBAG_LIB_${lib})
    set(_mfcalib_rosbag_ok FALSE)
  endif()
  list(APPEND _mfcalib_rosbag_paths ${MFCALIB_ROSBAG_LIB_${lib}})
endforeach()
if(_mfcalib_rosbag_ok AND MFCALIB_ROSLZ4_INCLUDE_DIR AND BZIP2_FOUND)
  add_library(mfcalib::rosbag_storage INTERFACE IMPORTED GLOBAL)
  # Debian nests the ROS 2 helper headers rosbag/bag.h includes one folder deep (pluginlib/pluginlib/...).
  set(_mfcalib_rosbag_includes ${MFCALIB_ROSBAG_INCLUDE_DIR})
  foreach(sub pluginlib class_loader rcpputils rcutils ament_index_cpp)
    if(IS_DIRECTORY ${MFCALIB_ROSBAG_INCLUDE_DIR}/${sub})
      list(APPEND _mfcalib_rosbag_includes ${MFCALIB_ROSBAG_INCLUDE_DIR}/${sub})
    endif()
  endforeach()
  set_target_properties(mfcalib::rosbag_storage PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_mfcalib_rosbag_includes}"
    INTERFACE_LINK_LIBRARIES "${_mfcalib_rosbag_paths};BZip2::BZip2")
  message(STATUS "ROS 1 bags: rosbag_storage found")
else()
  message(STATUS "ROS 1 bags: librosbag-storage-dev not found, `mfcalib import` reads ROS 2 bags only")
endif()
