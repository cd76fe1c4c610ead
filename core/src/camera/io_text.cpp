// The intrinsics formats of KITTI (calib.txt) and OpenCalib (calib.txt and JSON).
#include <Eigen/Dense>
#include <cmath>

#include "camera/readers.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::detail {

namespace fs = std::filesystem;

namespace {

const LabelledLine* findLabel(const std::vector<LabelledLine>& lines, const std::string& label) {
  for (const auto& l : lines)
    if (l.label == label) return &l;
  return nullptr;
}

Eigen::MatrixXd rowMajor(const fs::path& file, const LabelledLine& l, int rows, int cols) {
  const std::vector<double> v = parseNumberList(file, l.rest, l.label);
  if (static_cast<int>(v.size()) != rows * cols)
    throw Error(file, "line " + std::to_string(l.line_number) + ": " + l.label + " must hold " +
                          std::to_string(rows * cols) + " numbers (" + std::to_string(rows) + "x" +
                          std::to_string(cols) + "), got " + std::to_string(v.size()));
  Eigen::MatrixXd M(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) M(r, c) = v[static_cast<std::size_t>(r * cols + c)];
  return M;
}

// A 3x4 [R|t] (or a full 4x4) as a rigid transform; the message names the file and the line.
Isometry3d rigidFromRows(const fs::path& file, const LabelledLine& l) {
  const std::vector<double> v = parseNumberList(file, l.rest, l.label);
  if (v.size() != 12 && v.size() != 16)
    throw Error(file, "line " + std::to_string(l.line_number) + ": " + l.label +
                          " must hold 12 (3x4) or 16 (4x4) numbers, got " + std::to_string(v.size()));
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  for (std::size_t i = 0; i < v.size(); ++i) M(static_cast<int>(i / 4), static_cast<int>(i % 4)) = v[i];
  try {
    return isometryFromMatrix(M);
  } catch (const Error& e) {
    throw Error(file, l.label + ": " + e.what());
  }
}

}  // namespace

CameraFile readKittiCamera(const fs::path& file, const std::vector<LabelledLine>& lines) {
  CameraFile cf;
  cf.format = "kitti";
  cf.size_known = false;  // KITTI calib files do not state the image size
  const Eigen::MatrixXd P = rowMajor(file, *findLabel(lines, "P2"), 3, 4);
  const Eigen::Matrix3d K = P.leftCols<3>();
  setPinhole(file, K, "P2 (left 3x3)", &cf.camera);
  cf.camera.model = DistortionModel::kNone;  // rectified images

  const LabelledLine* tr = findLabel(lines, "Tr_velo_to_cam");
  if (!tr) tr = findLabel(lines, "Tr");  // KITTI odometry spells it "Tr"
  if (tr) {
    Isometry3d R0 = Isometry3d::Identity();
    if (const LabelledLine* r0 = findLabel(lines, "R0_rect")) {
      Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
      M.topLeftCorner<3, 3>() = rowMajor(file, *r0, 3, 3);
      try {
        R0 = isometryFromMatrix(M);
      } catch (const Error& e) {
        throw Error(file, std::string("R0_rect: ") + e.what());
      }
    }
    // P2 = K [I | b] projects points of the rectified cam0 frame; b = K^-1 P2(:,3) is camera 2's
    // offset from camera 0 (about 6 cm). Folding it in makes K * (T_camera_lidar X) equal
    // P2 R0_rect Tr_velo_to_cam X exactly, so the extrinsic is that of camera 2 itself.
    Isometry3d B = Isometry3d::Identity();
    B.translation() = K.inverse() * P.col(3);
    cf.T_camera_lidar = B * R0 * rigidFromRows(file, *tr);
  }
  return cf;
}

CameraFile readOpenCalibTxtCamera(const fs::path& file, const std::vector<LabelledLine>& lines) {
  CameraFile cf;
  cf.format = "opencalib-txt";
  cf.size_known = false;  // calib.txt holds K, D and T only
  setPinhole(file, rowMajor(file, *findLabel(lines, "K"), 3, 3), "K", &cf.camera);
  const LabelledLine* d = findLabel(lines, "D");
  if (!d) throw Error(file, "missing line 'D:' (distortion coefficients)");
  setDistortionByCount(file, parseNumberList(file, d->rest, "D"), "D", &cf.camera);
  // T maps LiDAR points into the camera frame (OpenCalib's lidar2camera convention).
  if (const LabelledLine* t = findLabel(lines, "T")) cf.T_camera_lidar = rigidFromRows(file, *t);
  return cf;
}

CameraFile readOpenCalibJsonCamera(const fs::path& file, const YAML::Node& root) {
  const std::string name = root.begin()->first.as<std::string>();
  const YAML::Node param = require(file, root.begin()->second, "param", name);
  CameraFile cf;
  cf.format = "opencalib-json";
  const std::string where = name + ".param";
  setPinhole(file, sizedMatrix(file, require(file, param, "cam_K", where), 3, 3, where + ".cam_K"), "cam_K",
             &cf.camera);
  const Eigen::MatrixXd D = sizedMatrix(file, require(file, param, "cam_dist", where), 1, -1, where + ".cam_dist");
  setDistortionByCount(file, std::vector<double>(D.data(), D.data() + D.size()), "cam_dist", &cf.camera);
  if (param["img_dist_w"] || param["img_dist_h"]) {
    cf.camera.width = integer(file, require(file, param, "img_dist_w", where), where + ".img_dist_w");
    cf.camera.height = integer(file, require(file, param, "img_dist_h", where), where + ".img_dist_h");
  } else {
    cf.size_known = false;
  }
  return cf;
}

}  // namespace mfcalib::detail
