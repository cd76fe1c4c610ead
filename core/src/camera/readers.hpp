#pragma once
// Private: one function per intrinsics format, called by readCameraFile() after it has recognised
// the content. Each returns a CameraFile that readCameraFile() checks and completes.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "io/file_format_util.hpp"
#include "mfcalib/core/camera_io.hpp"

namespace mfcalib::detail {

CameraFile readRosCamera(const std::filesystem::path& file, const YAML::Node& root);
CameraFile readOpenCvCamera(const std::filesystem::path& file, const YAML::Node& root);
CameraFile readKalibrCamera(const std::filesystem::path& file, const YAML::Node& root);
CameraFile readCanonicalCamera(const std::filesystem::path& file, const YAML::Node& root);
CameraFile readOpenCalibJsonCamera(const std::filesystem::path& file, const YAML::Node& root);
CameraFile readKittiCamera(const std::filesystem::path& file, const std::vector<LabelledLine>& lines);
CameraFile readOpenCalibTxtCamera(const std::filesystem::path& file, const std::vector<LabelledLine>& lines);

/// fx fy cx cy from a 3x3 camera matrix; rejects skew and a last row other than 0 0 1.
void setPinhole(const std::filesystem::path& file, const Eigen::MatrixXd& K, const std::string& what,
                CameraModel* camera);
/// Model and coefficients from the number of coefficients alone (OpenCV convention):
/// 0 none, 4 plumb_bob with k3 = 0, 5 plumb_bob, 8 rational_polynomial.
void setDistortionByCount(const std::filesystem::path& file, std::vector<double> coeffs, const std::string& what,
                          CameraModel* camera);
/// Model named in the file (ROS/Kalibr/canonical names); the count must fit (plumb_bob takes 4 or 5).
void setDistortionByName(const std::filesystem::path& file, const std::string& name, std::vector<double> coeffs,
                         CameraModel* camera);
/// The canonical coefficient names of a model, in OpenCV order ("k1", "k2", "p1", "p2", "k3").
std::vector<std::string> distortionNames(DistortionModel m);

}  // namespace mfcalib::detail
