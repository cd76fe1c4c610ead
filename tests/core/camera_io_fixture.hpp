#pragma once
// Shared by the camera intrinsics tests: a temporary folder per test, an error matcher, and a ROS
// camera_info file whose every value the tests compare.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/error.hpp"
#include "temp_dir_fixture.hpp"

namespace mfcalib::test {

namespace fs = std::filesystem;

class CameraIo : public TempDirTest {
 protected:
  CameraIo() : TempDirTest("camera_io") {}
  // The reader must throw one mfcalib::Error that names the file and contains `problem`.
  void expectError(const fs::path& file, const std::string& problem) {
    expectOneLineError(file, problem, [](const fs::path& f) { readCameraFile(f); });
  }
};

inline void expectCoeffs(const CameraModel& c, const std::vector<double>& d) {
  ASSERT_EQ(c.distortion.size(), d.size());
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_DOUBLE_EQ(c.distortion[i], d[i]) << "coefficient " << i;
}

inline const char* kRos =
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_name: narrow_stereo\n"
    "camera_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [412.5, 0, 318.25, 0, 413.75, 241.5, 0, 0, 1]\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients:\n"
    "  rows: 1\n"
    "  cols: 5\n"
    "  data: [-0.28, 0.07, 0.0012, -0.0004, 0.01]\n"
    "rectification_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    "projection_matrix:\n"
    "  rows: 3\n"
    "  cols: 4\n"
    "  data: [412.5, 0, 318.25, 0, 0, 413.75, 241.5, 0, 0, 0, 1, 0]\n";

inline void expectRosValues(const CameraFile& f) {
  EXPECT_EQ(f.format, "ros");
  EXPECT_TRUE(f.size_known);
  EXPECT_EQ(f.camera.width, 640);
  EXPECT_EQ(f.camera.height, 480);
  EXPECT_DOUBLE_EQ(f.camera.fx, 412.5);
  EXPECT_DOUBLE_EQ(f.camera.fy, 413.75);
  EXPECT_DOUBLE_EQ(f.camera.cx, 318.25);
  EXPECT_DOUBLE_EQ(f.camera.cy, 241.5);
  EXPECT_EQ(f.camera.model, DistortionModel::kPlumbBob);
  expectCoeffs(f.camera, {-0.28, 0.07, 0.0012, -0.0004, 0.01});
  EXPECT_FALSE(f.T_camera_lidar.has_value());
}


}  // namespace mfcalib::test
