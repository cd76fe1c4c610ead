#pragma once
// Shared by the capture tests: a temporary folder per test holding a small synthetic capture
// (640x480 camera, a wall of points 10 m ahead with 3 NaN points and no intensity), and helpers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/image_io.hpp"

namespace mfcalib::test {

namespace fs = std::filesystem;

inline const fs::path kRealA = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-a";
inline const fs::path kRealB = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-b";

inline bool contains(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines)
    if (l.find(part) != std::string::npos) return true;
  return false;
}

inline std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += "\n  " + l;
  return s;
}

inline std::string withCommas(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

// LiDAR x forward, y left, z up; camera x right, y down, z forward.
inline Isometry3d axesSwap() {
  Isometry3d T = Isometry3d::Identity();
  T.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  T.translation() = Eigen::Vector3d(0.05, -0.1, 0.02);
  return T;
}

class CaptureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mfcalib_capture_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }
  // A 640x480 camera, a wall of points 10 m ahead (plus 3 NaN points, no intensity), an image.
  void writeSmallCapture(int image_w = 640, int image_h = 480) {
    std::ostringstream pcd;
    std::vector<std::string> rows;
    for (int i = -20; i <= 20; ++i)
      for (int j = -10; j <= 10; ++j) rows.push_back("10 " + std::to_string(i * 0.15) + " " + std::to_string(j * 0.15));
    rows.insert(rows.begin() + 5, "nan nan nan");
    rows.insert(rows.begin() + 50, "nan 1 2");
    rows.push_back("3 nan 1");
    pcd << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << rows.size()
        << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << rows.size() << "\nDATA ascii\n";
    for (const auto& r : rows) pcd << r << "\n";
    write("cloud.pcd", pcd.str());
    points_ = rows.size() - 3;
    Image8 img;
    img.width = image_w;
    img.height = image_h;
    img.channels = 1;
    img.data.assign(static_cast<std::size_t>(image_w) * image_h, 128);
    writeImage8(dir_ / "image.png", img);
    CameraModel cam;
    cam.width = 640;
    cam.height = 480;
    cam.fx = cam.fy = 500;
    cam.cx = 319.5;
    cam.cy = 239.5;
    cam.check();
    writeCameraYaml(dir_ / "camera.yaml", cam);
    Extrinsic e;
    e.T_camera_lidar = axesSwap();
    writeExtrinsicFile(dir_ / "initial.yaml", e);
  }
  CaptureManifest smallManifest() {
    CaptureManifest m;
    m.dir = dir_;
    m.lidar_model = "avia";
    m.cloud = "cloud.pcd";
    m.image = "image.png";
    m.camera = "camera.yaml";
    m.initial_extrinsic = fs::path("initial.yaml");
    return m;
  }
  fs::path dir_;
  std::size_t points_ = 0;
};


}  // namespace mfcalib::test
