// The YAML intrinsics formats: ROS camera_info, OpenCV FileStorage and Kalibr camchain.
#include <cmath>

#include "camera/readers.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::detail {

namespace fs = std::filesystem;

namespace {

// A matrix given either as {rows, cols, data} (ROS, OpenCV) or as a plain (possibly nested) list.
Eigen::MatrixXd anyMatrix(const fs::path& file, const YAML::Node& node, int rows, int cols, const std::string& what) {
  if (node.IsMap()) return sizedMatrix(file, node, rows, cols, what);
  return matrix(file, node, rows, cols, what);
}

std::vector<double> anyVector(const fs::path& file, const YAML::Node& node, const std::string& what) {
  if (node.IsMap()) {
    const Eigen::MatrixXd M = sizedMatrix(file, node, -1, -1, what);
    if (M.rows() != 1 && M.cols() != 1 && M.size() != 0)
      throw Error(file, what + " must be a single row or column, got " + std::to_string(M.rows()) + "x" +
                            std::to_string(M.cols()));
    std::vector<double> v;
    for (int r = 0; r < M.rows(); ++r)
      for (int c = 0; c < M.cols(); ++c) v.push_back(M(r, c));
    return v;
  }
  return numbers(file, node, what);
}

// The first of several spellings that is present, or an undefined node.
YAML::Node firstOf(const YAML::Node& root, std::initializer_list<const char*> keys, std::string* which) {
  for (const char* k : keys) {
    if (root[k]) {
      *which = k;
      return root[k];
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

}  // namespace

CameraFile readRosCamera(const fs::path& file, const YAML::Node& root) {
  CameraFile cf;
  cf.format = "ros";
  CameraModel& c = cf.camera;
  c.width = integer(file, require(file, root, "image_width"), "image_width");
  c.height = integer(file, require(file, root, "image_height"), "image_height");
  setPinhole(file, anyMatrix(file, require(file, root, "camera_matrix"), 3, 3, "camera_matrix"), "camera_matrix", &c);
  std::vector<double> d;
  if (root["distortion_coefficients"])
    d = anyVector(file, root["distortion_coefficients"], "distortion_coefficients");
  else if (root["distortion_model"])
    throw Error(file, "missing key 'distortion_coefficients'");
  if (root["distortion_model"])
    setDistortionByName(file, text(file, root["distortion_model"], "distortion_model"), d, &c);
  else
    setDistortionByCount(file, d, "distortion_coefficients", &c);
  return cf;
}

CameraFile readOpenCvCamera(const fs::path& file, const YAML::Node& root) {
  CameraFile cf;
  cf.format = "opencv";
  CameraModel& c = cf.camera;
  std::string key;
  const YAML::Node K = firstOf(root, {"camera_matrix", "cameraMatrix", "Camera_Matrix", "K", "intrinsic_matrix"}, &key);
  if (!K) throw Error(file, "missing key 'camera_matrix' (OpenCV FileStorage file without a camera matrix)");
  setPinhole(file, anyMatrix(file, K, 3, 3, key), key, &c);

  std::string dkey;
  const YAML::Node D = firstOf(root,
                               {"distortion_coefficients", "dist_coeffs", "distCoeffs", "Distortion_Coefficients", "D",
                                "distortion"},
                               &dkey);
  const std::vector<double> d = D ? anyVector(file, D, dkey) : std::vector<double>{};
  if (root["distortion_model"]) {
    setDistortionByName(file, text(file, root["distortion_model"], "distortion_model"), d, &c);
  } else if (root["fisheye_model"] && integer(file, root["fisheye_model"], "fisheye_model") != 0) {
    setDistortionByName(file, "equidistant", d, &c);  // OpenCV's calibration sample with the fisheye flag
  } else {
    setDistortionByCount(file, d, dkey.empty() ? "distortion" : dkey, &c);
  }

  std::string skey;
  const YAML::Node size = firstOf(root, {"image_size", "imageSize", "resolution"}, &skey);
  if (root["image_width"] || root["image_height"]) {
    c.width = integer(file, require(file, root, "image_width"), "image_width");
    c.height = integer(file, require(file, root, "image_height"), "image_height");
  } else if (size) {
    const std::vector<double> wh = numbers(file, size, skey);
    if (wh.size() != 2) throw Error(file, skey + " must be [width, height], got " + std::to_string(wh.size()) + " numbers");
    c.width = integer(file, YAML::Node(formatNumber(wh[0])), skey + "[0]");
    c.height = integer(file, YAML::Node(formatNumber(wh[1])), skey + "[1]");
  } else {
    cf.size_known = false;
  }
  return cf;
}

CameraFile readKalibrCamera(const fs::path& file, const YAML::Node& root) {
  const YAML::Node cam = require(file, root, "cam0");
  CameraFile cf;
  cf.format = "kalibr";
  CameraModel& c = cf.camera;
  if (cam["camera_model"]) {
    const std::string model = text(file, cam["camera_model"], "cam0.camera_model");
    if (model != "pinhole")
      throw Error(file, "cam0.camera_model '" + model + "' is not supported (only pinhole; omni, ds and eucm are not)");
  }
  const std::vector<double> k = numbers(file, require(file, cam, "intrinsics", "cam0"), "cam0.intrinsics");
  if (k.size() != 4)
    throw Error(file, "cam0.intrinsics must be [fu, fv, pu, pv] (4 numbers), got " + std::to_string(k.size()));
  c.fx = k[0];
  c.fy = k[1];
  c.cx = k[2];
  c.cy = k[3];
  const std::vector<double> d = numbers(file, require(file, cam, "distortion_coeffs", "cam0"), "cam0.distortion_coeffs");
  const std::string model = text(file, require(file, cam, "distortion_model", "cam0"), "cam0.distortion_model");
  if (model != "radtan" && model != "equidistant" && model != "none")
    throw Error(file, "cam0.distortion_model '" + model + "' is not supported (radtan, equidistant or none)");
  setDistortionByName(file, model, d, &c);
  const std::vector<double> res = numbers(file, require(file, cam, "resolution", "cam0"), "cam0.resolution");
  if (res.size() != 2)
    throw Error(file, "cam0.resolution must be [width, height], got " + std::to_string(res.size()) + " numbers");
  c.width = integer(file, YAML::Node(formatNumber(res[0])), "cam0.resolution[0]");
  c.height = integer(file, YAML::Node(formatNumber(res[1])), "cam0.resolution[1]");
  // T_cam_imu and T_cn_cnm1 relate cameras and an IMU, not the LiDAR: ignored on purpose.
  return cf;
}

}  // namespace mfcalib::detail
