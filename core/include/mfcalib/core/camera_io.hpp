#pragma once
// Camera intrinsics files. readCameraFile() picks the reader by content, not by name:
//   ROS camera_info YAML          (image_width, camera_matrix.data, distortion_model, distortion_coefficients)
//   OpenCV FileStorage YAML       (%YAML:1.0, !!opencv-matrix camera_matrix / distortion_coefficients)
//   Kalibr camchain YAML          (cam0: intrinsics [fu fv pu pv], distortion_model radtan|equidistant, resolution)
//   KITTI calib.txt               (P2: 3x4; R0_rect, Tr_velo_to_cam when present)
//   OpenCalib JSON                (center_camera-intrinsic.json: param.cam_K, param.cam_dist, img_dist_w/h)
//   OpenCalib calib.txt           (K:, D:, T: rows, as in shared/data/real/pjlab-p64-road-a)
//   canonical camera.yaml         (this project's format; see docs/file-formats.md)
// Some formats carry no image size (OpenCalib calib.txt, KITTI): then width/height stay 0 and
// CameraFile::size_known is false, so the caller can take the size from the image.
// Distortion by count where the format does not name it: 4 = plumb_bob with k3 = 0, 5 = plumb_bob,
// 8 = rational_polynomial. KITTI's extrinsic is camera 2's own: [I | K^-1 P2(:,3)] R0_rect Tr_velo_to_cam,
// so that K * T_camera_lidar * X reproduces P2 R0_rect Tr_velo_to_cam X.
#include <filesystem>
#include <optional>
#include <string>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib {

struct CameraFile {
  CameraModel camera;
  bool size_known = true;             ///< false when the format does not state the image size
  std::string format;                 ///< "ros", "opencv", "kalibr", "kitti", "opencalib-json", "opencalib-txt", "mfcalib"
  std::optional<Isometry3d> T_camera_lidar;  ///< when the file also holds the extrinsic (KITTI, OpenCalib txt)
};

/// Throws mfcalib::Error("FILE: problem") for unknown formats, missing keys, wrong matrix shapes.
/// The returned camera has passed CameraModel::check() unless size_known is false (then check()
/// must be called after the size is filled in).
CameraFile readCameraFile(const std::filesystem::path& file);

/// The canonical camera.yaml (atomic write).
void writeCameraYaml(const std::filesystem::path& file, const CameraModel& camera);

}  // namespace mfcalib
