#pragma once
// Extrinsic files. The canonical format (YAML, or JSON with the same keys) names everything:
//   T_camera_lidar: 4x4 (rows), T_lidar_camera: its inverse, translation {x,y,z} (m),
//   quaternion {w,x,y,z}, frames {parent: camera, child: lidar}.
// Readers accept the canonical file, 4x4 (or 3x4) text matrices other tools write, and OpenCalib's
// JSON (top_center_lidar-to-center_camera-extrinsic.json). Exporters write a ROS 2
// static_transform_publisher command, a URDF fixed joint, and a KITTI Tr_velo_to_cam line.
//
// The camera frame is the optical frame (x right, y down, z forward), what ROS calls
// <camera>_optical_frame; the exports use Extrinsic::camera_frame as the parent's name.
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "mfcalib/core/se3.hpp"

namespace mfcalib {

struct Extrinsic {
  Isometry3d T_camera_lidar = Isometry3d::Identity();
  std::string camera_frame = "camera";
  std::string lidar_frame = "lidar";
  std::string format;  ///< what it was read from: "mfcalib", "opencalib-json", "matrix", "kitti", "opencalib-txt"
};

/// By content: canonical YAML/JSON, OpenCalib JSON, plain 4x4/3x4 text, a KITTI calib file
/// (Tr_velo_to_cam, with R0_rect and P2 when present) or OpenCalib calib.txt (T:). Throws
/// mfcalib::Error ("FILE: problem") on missing keys, wrong shapes, a matrix that is not a rigid
/// transform, or redundant canonical keys that disagree (naming them).
Extrinsic readExtrinsicFile(const std::filesystem::path& file);

/// Canonical YAML (.yaml/.yml) or JSON (.json) by extension; atomic. Other extensions throw.
void writeExtrinsicFile(const std::filesystem::path& file, const Extrinsic& extrinsic);

/// `ros2 run tf2_ros static_transform_publisher --x .. --y .. --z .. --qx .. --qy .. --qz .. --qw ..
///  --frame-id camera --child-frame-id lidar` (publishes T_camera_lidar: lidar pose in camera frame).
std::string toRos2StaticTransform(const Extrinsic& e);
/// `<joint name="camera_to_lidar" type="fixed"> <origin xyz rpy/> ...`
std::string toUrdfJoint(const Extrinsic& e);
/// `Tr_velo_to_cam: r00 r01 r02 t0 r10 ...` (3x4 row-major).
std::string toKittiLine(const Extrinsic& e);

/// URDF/ROS fixed-axis roll-pitch-yaw (radians) with R = Rz(yaw) Ry(pitch) Rx(roll); pitch in
/// [-pi/2, pi/2]. At pitch = +-pi/2 (gimbal lock) roll is set to 0 and yaw carries the rest.
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);
Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy);

}  // namespace mfcalib
