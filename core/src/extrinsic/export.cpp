// Extrinsic writers: the canonical YAML/JSON file and the exports to ROS 2, URDF and KITTI.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/file_format_util.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/extrinsic_io.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
using detail::formatNumber;

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r,
  // R(1,0) = sin y cos p, R(0,0) = cos y cos p. Pitch through atan2, not asin: a camera-from-LiDAR
  // rotation sits next to pitch = -90 deg, where asin loses half the digits.
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  if (cp < 1e-12) {
    // Gimbal lock: only yaw - roll (pitch = +90 deg) or yaw + roll (-90 deg) is defined; put it in yaw.
    // With roll = 0: R(0,1) = -sin y, R(1,1) = cos y.
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {

// The rotation as a quaternion with w >= 0 (q and -q are the same rotation; pick one for diffs).
Eigen::Quaterniond canonicalQuaternion(const Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

std::string yamlString(const std::string& s) { return nlohmann::json(s).dump(); }  // JSON strings are YAML too

void yamlMatrix(std::ostringstream& os, const std::string& key, const Eigen::Matrix4d& M) {
  os << key << ":\n";
  for (int r = 0; r < 4; ++r) {
    os << "  - [";
    for (int c = 0; c < 4; ++c) os << (c ? ", " : "") << formatNumber(M(r, c));
    os << "]\n";
  }
}

std::string canonicalYaml(const Extrinsic& e) {
  const Eigen::Quaterniond q = canonicalQuaternion(e.T_camera_lidar);
  const Eigen::Vector3d t = e.T_camera_lidar.translation();
  std::ostringstream os;
  os << "# Extrinsic calibration (mfcalib canonical format, see docs/file-formats.md).\n"
     << "# T_camera_lidar maps LiDAR points into the camera frame: p_camera = T_camera_lidar * p_lidar.\n"
     << "# The redundant keys must agree; readers check them.\n"
     << "format: mfcalib-extrinsic/1\n"
     << "frames: {parent: " << yamlString(e.camera_frame) << ", child: " << yamlString(e.lidar_frame) << "}\n";
  yamlMatrix(os, "T_camera_lidar", e.T_camera_lidar.matrix());
  yamlMatrix(os, "T_lidar_camera", e.T_camera_lidar.inverse().matrix());
  os << "translation: {x: " << formatNumber(t.x()) << ", y: " << formatNumber(t.y()) << ", z: " << formatNumber(t.z())
     << "}  # m, LiDAR origin in the camera frame\n"
     << "quaternion: {w: " << formatNumber(q.w()) << ", x: " << formatNumber(q.x()) << ", y: " << formatNumber(q.y())
     << ", z: " << formatNumber(q.z()) << "}  # rotation of T_camera_lidar\n";
  return os.str();
}

nlohmann::json jsonMatrix(const Eigen::Matrix4d& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return rows;
}

std::string canonicalJson(const Extrinsic& e) {
  const Eigen::Quaterniond q = canonicalQuaternion(e.T_camera_lidar);
  const Eigen::Vector3d t = e.T_camera_lidar.translation();
  nlohmann::ordered_json j;
  j["format"] = "mfcalib-extrinsic/1";
  j["frames"] = {{"parent", e.camera_frame}, {"child", e.lidar_frame}};
  j["T_camera_lidar"] = jsonMatrix(e.T_camera_lidar.matrix());
  j["T_lidar_camera"] = jsonMatrix(e.T_camera_lidar.inverse().matrix());
  j["translation"] = {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}};
  j["quaternion"] = {{"w", q.w()}, {"x", q.x()}, {"y", q.y()}, {"z", q.z()}};
  return j.dump(2) + "\n";
}

}  // namespace

void writeExtrinsicFile(const fs::path& file, const Extrinsic& extrinsic) {
  const std::string ext = file.extension().string();
  if (ext == ".yaml" || ext == ".yml")
    writeTextAtomic(file, canonicalYaml(extrinsic));
  else if (ext == ".json")
    writeTextAtomic(file, canonicalJson(extrinsic));
  else
    throw Error(file, "extension '" + ext + "' is neither .yaml/.yml nor .json");
}

std::string toRos2StaticTransform(const Extrinsic& e) {
  // tf2 publishes the child's pose in the parent frame, i.e. T_parent_child = T_camera_lidar.
  const Eigen::Quaterniond q = canonicalQuaternion(e.T_camera_lidar);
  const Eigen::Vector3d t = e.T_camera_lidar.translation();
  std::ostringstream os;
  os << "ros2 run tf2_ros static_transform_publisher --x " << formatNumber(t.x()) << " --y " << formatNumber(t.y())
     << " --z " << formatNumber(t.z()) << " --qx " << formatNumber(q.x()) << " --qy " << formatNumber(q.y())
     << " --qz " << formatNumber(q.z()) << " --qw " << formatNumber(q.w()) << " --frame-id " << e.camera_frame
     << " --child-frame-id " << e.lidar_frame;
  return os.str();
}

std::string toUrdfJoint(const Extrinsic& e) {
  // The joint origin is the child link's pose in the parent link: T_camera_lidar again.
  const Eigen::Vector3d t = e.T_camera_lidar.translation();
  const Eigen::Vector3d rpy = rpyFromRotation(e.T_camera_lidar.linear());
  std::ostringstream os;
  os << "<joint name=\"" << e.camera_frame << "_to_" << e.lidar_frame << "\" type=\"fixed\">\n"
     << "  <parent link=\"" << e.camera_frame << "\"/>\n"
     << "  <child link=\"" << e.lidar_frame << "\"/>\n"
     << "  <origin xyz=\"" << formatNumber(t.x()) << " " << formatNumber(t.y()) << " " << formatNumber(t.z())
     << "\" rpy=\"" << formatNumber(rpy.x()) << " " << formatNumber(rpy.y()) << " " << formatNumber(rpy.z())
     << "\"/>\n"
     << "</joint>\n";
  return os.str();
}

std::string toKittiLine(const Extrinsic& e) {
  const Eigen::Matrix4d M = e.T_camera_lidar.matrix();
  std::string line = "Tr_velo_to_cam:";
  char buf[40];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), " %.12e", M(r, c));  // KITTI's own spelling of numbers
      line += buf;
    }
  return line;
}

}  // namespace mfcalib
