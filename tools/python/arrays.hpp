#pragma once
// Conversions between the project's containers and numpy: clouds as structured arrays (one named
// field per point field: x y z float32, intensity float32, then the file's fields in their declared
// types), images as uint8/uint16 arrays (height, width[, channels]), poses as 4x4 float64 arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::py_binding {

namespace py = pybind11;

py::array cloudToNumpy(const PointCloud& cloud);
PointCloud cloudFromNumpy(const py::array& array);
py::array imageToNumpy(const Image8& image);
py::array_t<double> poseToNumpy(const Isometry3d& T);
Isometry3d poseFromNumpy(const py::array_t<double>& T);
py::dict cameraToDict(const CameraModel& camera);

}  // namespace mfcalib::py_binding
