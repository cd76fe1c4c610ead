// Extrinsic files: canonical round trips and their consistency check, foreign readers, malformed
// inputs, and the ROS 2 / URDF / KITTI exports checked against independent conventions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>
#include <iomanip>
#include <regex>
#include <sstream>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "temp_dir_fixture.hpp"

using namespace mfcalib;
namespace fs = std::filesystem;

namespace {

class ExtrinsicIo : public mfcalib::test::TempDirTest {
 protected:
  ExtrinsicIo() : TempDirTest("extrinsic_io") {}
  void expectError(const fs::path& file, const std::string& problem) {
    expectOneLineError(file, problem, [](const fs::path& f) { readExtrinsicFile(f); });
  }
};

// A LiDAR (x forward, z up) looking along the camera's optical axis (z forward, y down), slightly
// rotated and offset: what a real rig looks like.
Isometry3d typicalRig() {
  Eigen::Matrix3d R_axes;
  R_axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // camera x = -lidar y, camera y = -lidar z, camera z = lidar x
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1, -0.4).normalized()).toRotationMatrix();
  Isometry3d T = Isometry3d::Identity();
  T.linear() = tilt * R_axes;
  T.translation() = Eigen::Vector3d(0.051, -0.1234567, -0.08);
  return T;
}

// The three elementary rotations, written out (not through the code under test).
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

std::vector<double> numbersIn(const std::string& s) {
  std::vector<double> v;
  std::istringstream in(s);
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

}  // namespace

TEST_F(ExtrinsicIo, CanonicalYamlAndJsonRoundTrip) {
  Extrinsic e;
  e.T_camera_lidar = typicalRig();
  e.camera_frame = "front_camera_optical";
  e.lidar_frame = "livox frame";  // a blank must survive quoting
  for (const char* name : {"extrinsic.yaml", "extrinsic.json"}) {
    const fs::path p = dir_ / name;
    writeExtrinsicFile(p, e);
    const Extrinsic r = readExtrinsicFile(p);
    EXPECT_EQ(r.format, "mfcalib");
    EXPECT_EQ(r.camera_frame, "front_camera_optical");
    EXPECT_EQ(r.lidar_frame, "livox frame");
    EXPECT_LT((r.T_camera_lidar.matrix() - e.T_camera_lidar.matrix()).norm(), 1e-14) << name;
  }
  EXPECT_THROW(writeExtrinsicFile(dir_ / "extrinsic.txt", e), Error);
}

TEST_F(ExtrinsicIo, CanonicalKeysMustAgree) {
  Extrinsic e;
  e.T_camera_lidar = typicalRig();
  const fs::path p = dir_ / "good.yaml";
  writeExtrinsicFile(p, e);
  std::string text;
  {
    std::ifstream in(p);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Edit one redundant key, as a user would by hand, and forget the others.
  const std::size_t t = text.find("translation: {x: ");
  ASSERT_NE(t, std::string::npos);
  std::string moved = text;
  moved.replace(t, 17, "translation: {x: 9");  // x gains a leading 9: metres off
  expectError(write("moved.yaml", moved), "translation disagrees with T_camera_lidar");

  std::string turned = text;
  const std::size_t q = turned.find("quaternion: {w: ");
  ASSERT_NE(q, std::string::npos);
  const std::size_t qe = turned.find('}', q);
  turned.replace(q, qe - q + 1, "quaternion: {w: 1, x: 0, y: 0, z: 0}");
  expectError(write("turned.yaml", turned), "disagrees with T_camera_lidar");

  // Only the inverse given: read as its inverse.
  const Isometry3d T = typicalRig();
  std::ostringstream only_inverse;
  only_inverse << "T_lidar_camera:\n";
  const Eigen::Matrix4d Mi = T.inverse().matrix();
  for (int r = 0; r < 4; ++r)
    only_inverse << "  - [" << std::setprecision(17) << Mi(r, 0) << ", " << Mi(r, 1) << ", " << Mi(r, 2) << ", "
                 << Mi(r, 3) << "]\n";
  const Extrinsic inv = readExtrinsicFile(write("inverse_only.yaml", only_inverse.str()));
  EXPECT_LT((inv.T_camera_lidar.matrix() - T.matrix()).norm(), 1e-12);

  // T_lidar_camera equal to T_camera_lidar (a classic mistake): named.
  std::ostringstream both;
  both << "T_camera_lidar:\n";
  for (int r = 0; r < 4; ++r)
    both << "  - [" << std::setprecision(17) << Mi(r, 0) << ", " << Mi(r, 1) << ", " << Mi(r, 2) << ", " << Mi(r, 3)
         << "]\n";
  both << only_inverse.str();
  expectError(write("both_same.yaml", both.str()), "T_lidar_camera disagrees with T_camera_lidar");
}

TEST_F(ExtrinsicIo, PlainMatrices) {
  Eigen::Matrix4d M = typicalRig().matrix();
  std::ostringstream rows4, rows3, commas, one_line;
  rows4 << std::setprecision(17);
  rows3 << std::setprecision(17);
  commas << std::setprecision(17);
  one_line << std::setprecision(17);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      rows4 << M(r, c) << (c < 3 ? "  " : "\n");
      if (r < 3) rows3 << M(r, c) << (c < 3 ? " " : "\n");
      commas << M(r, c) << (c < 3 ? ", " : "\n");
      if (r < 3) one_line << M(r, c) << " ";
    }
  }
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"rows4.txt", "# T_camera_lidar from a spreadsheet\n" + rows4.str()},
           {"rows3.txt", rows3.str()},
           {"commas.csv", commas.str()},
           {"one_line.txt", one_line.str() + "\n"}}) {
    const Extrinsic e = readExtrinsicFile(write(name, text));
    EXPECT_EQ(e.format, "matrix") << name;
    EXPECT_LT((e.T_camera_lidar.matrix() - M).norm(), 1e-12) << name;
  }
}

TEST_F(ExtrinsicIo, MalformedMatrices) {
  expectError(write("empty.txt", ""), "empty");
  expectError(write("last_row.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0.5 1\n"), "last row");
  expectError(write("scaled.txt", "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n"), "not a rotation");
  expectError(write("mirror.txt", "1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n"), "not a rotation");
  expectError(write("three.txt", "1 0 0\n0 1 0\n0 0 1\n"), "row 1 has 3 numbers");
  expectError(write("two_rows.txt", "1 0 0 0\n0 1 0 0\n"), "got 2 rows");
  expectError(write("short_line.txt", "1 0 0 0 0 1 0 0 0 0 1\n"), "one line of 11 numbers");
  expectError(write("nonnumeric.yaml", "T_camera_lidar:\n  - [1, 0, 0, zero]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n"
                                       "  - [0, 0, 0, 1]\n"),
              "is not a number (got 'zero')");
  expectError(write("shape.yaml", "T_camera_lidar:\n  - [1, 0, 0]\n  - [0, 1, 0]\n  - [0, 0, 1]\n"),
              "T_camera_lidar must be 4x4, got 3x3");
  expectError(write("nokey.yaml", "frames: {parent: camera, child: lidar}\n"), "missing key 'T_camera_lidar'");
  expectError(write("badquat.yaml", "translation: {x: 0, y: 0, z: 0}\nquaternion: {w: 2, x: 0, y: 0, z: 0}\n"),
              "quaternion is not of unit length");
  expectError(write("format.yaml", "format: mfcalib-extrinsic/7\nT_camera_lidar: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"),
              "not mfcalib-extrinsic/1");
  expectError(write("opencalib_3x3.json", R"({"a-to-b-extrinsic": {"param": {"sensor_calib":
      {"rows": 3, "cols": 3, "data": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}}})"),
              "sensor_calib must be Nx4, got 3x3");
  expectError(dir_ / "absent.yaml", "does not exist");
  expectError(write("cloud.bin", std::string("\0\0\x80?\0\0\0@", 8)), "binary file, not an extrinsic file");
  expectError(write("c-intrinsic.json", R"({"c-intrinsic": {"param": {"cam_K": {}}}})"), "not an extrinsic file");
}

TEST_F(ExtrinsicIo, RealRoadBOpenCalibJson) {
  const fs::path p =
      fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-b/top_center_lidar-to-center_camera-extrinsic.json";
  if (!fs::exists(p)) GTEST_SKIP() << "real capture not found: " << p;
  const Extrinsic e = readExtrinsicFile(p);
  EXPECT_EQ(e.format, "opencalib-json");
  EXPECT_EQ(e.camera_frame, "center_camera");
  EXPECT_EQ(e.lidar_frame, "top_center_lidar");
  Eigen::Matrix4d expected;
  expected << 0.0125908, -0.999895, -0.00713773, -0.0322306, 0.0119283, 0.00728786, -0.999902, -0.352079, 0.99985,
      0.0125045, 0.0120187, -0.574468, 0, 0, 0, 1;
  EXPECT_LT((e.T_camera_lidar.matrix() - expected).norm(), 1e-5);  // re-orthonormalised 6-digit numbers
  const Eigen::Vector3d t_expected = expected.topRightCorner<3, 1>();
  EXPECT_EQ(e.T_camera_lidar.translation(), t_expected);
  // A LiDAR looking forward: its x axis is the camera's optical axis.
  EXPECT_GT((e.T_camera_lidar.linear() * Eigen::Vector3d::UnitX()).z(), 0.99);
}

TEST_F(ExtrinsicIo, RealRoadACalibTxtAsExtrinsic) {
  const fs::path p = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-a/calib.txt";
  if (!fs::exists(p)) GTEST_SKIP() << "real capture not found: " << p;
  const Extrinsic e = readExtrinsicFile(p);
  EXPECT_EQ(e.format, "opencalib-txt");
  EXPECT_DOUBLE_EQ(e.T_camera_lidar.translation().y(), -0.396685);
  EXPECT_NEAR(e.T_camera_lidar(2, 0), 0.999405, 1e-5);
}

TEST_F(ExtrinsicIo, UrdfRpyReproducesTheRotation) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  std::vector<Eigen::Matrix3d> rotations = {typicalRig().linear(), Eigen::Matrix3d::Identity(),
                                            Rz(0.3) * Ry(M_PI / 2) * Rx(0.2),    // gimbal lock, pitch +90
                                            Rz(-1.0) * Ry(-M_PI / 2) * Rx(0.5),   // gimbal lock, pitch -90
                                            Rz(2.0) * Ry(-M_PI / 2 + 1e-7) * Rx(-0.4)};  // next to it
  for (int i = 0; i < 200; ++i)
    rotations.push_back(Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix());
  const std::regex rpy_re("rpy=\"([^\"]+)\"");
  const std::regex xyz_re("xyz=\"([^\"]+)\"");
  for (const auto& R : rotations) {
    Extrinsic e;
    e.T_camera_lidar.linear() = R;
    e.T_camera_lidar.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
    const std::string urdf = toUrdfJoint(e);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(urdf, m, rpy_re)) << urdf;
    const std::vector<double> rpy = numbersIn(m[1]);
    ASSERT_EQ(rpy.size(), 3u);
    // URDF: fixed-axis roll about x, then pitch about y, then yaw about z: R = Rz(y) Ry(p) Rx(r).
    EXPECT_LT((Rz(rpy[2]) * Ry(rpy[1]) * Rx(rpy[0]) - R).norm(), 1e-9) << urdf;
    ASSERT_TRUE(std::regex_search(urdf, m, xyz_re));
    EXPECT_EQ(numbersIn(m[1]), (std::vector<double>{0.1, -0.2, 0.3}));
  }
  Extrinsic e;
  const std::string urdf = toUrdfJoint(e);
  EXPECT_NE(urdf.find("<parent link=\"camera\"/>"), std::string::npos);
  EXPECT_NE(urdf.find("<child link=\"lidar\"/>"), std::string::npos);
  EXPECT_NE(urdf.find("type=\"fixed\""), std::string::npos);
}

TEST_F(ExtrinsicIo, Ros2StaticTransformIsTCameraLidar) {
  Extrinsic e;
  e.T_camera_lidar = typicalRig();
  const std::string cmd = toRos2StaticTransform(e);
  auto flag = [&](const std::string& name) {
    const std::regex re("--" + name + " (\\S+)");
    std::smatch m;
    EXPECT_TRUE(std::regex_search(cmd, m, re)) << name << " missing in " << cmd;
    return m[1].str();
  };
  EXPECT_EQ(cmd.rfind("ros2 run tf2_ros static_transform_publisher ", 0), 0u) << cmd;
  EXPECT_EQ(flag("frame-id"), "camera");        // parent
  EXPECT_EQ(flag("child-frame-id"), "lidar");  // child: the pose of the lidar in the camera frame
  const Eigen::Quaterniond q(std::stod(flag("qw")), std::stod(flag("qx")), std::stod(flag("qy")), std::stod(flag("qz")));
  const Eigen::Vector3d t(std::stod(flag("x")), std::stod(flag("y")), std::stod(flag("z")));
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  // tf applies the published transform to child-frame points: p_parent = q * p_child + t.
  for (const Eigen::Vector3d& p_lidar : {Eigen::Vector3d(10, 1, -0.5), Eigen::Vector3d(-3, 4, 2)})
    EXPECT_LT((q * p_lidar + t - e.T_camera_lidar * p_lidar).norm(), 1e-12);
}

TEST_F(ExtrinsicIo, KittiLineRoundTrip) {
  Extrinsic e;
  e.T_camera_lidar = typicalRig();
  const std::string line = toKittiLine(e);
  EXPECT_EQ(line.rfind("Tr_velo_to_cam: ", 0), 0u);
  const std::vector<double> v = numbersIn(line.substr(line.find(':') + 1));
  ASSERT_EQ(v.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(v[i], e.T_camera_lidar(i / 4, i % 4), 1e-12);
  const Extrinsic r = readExtrinsicFile(write("calib_velo.txt", line + "\n"));
  EXPECT_EQ(r.format, "kitti");
  EXPECT_LT((r.T_camera_lidar.matrix() - e.T_camera_lidar.matrix()).norm(), 1e-11);
}
