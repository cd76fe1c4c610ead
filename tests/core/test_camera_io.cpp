// Camera intrinsics readers: every format on a small file written here (every parameter compared),
// recognition by content, and the real OpenCalib files. Malformed inputs: test_camera_io_malformed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "core/camera_io_fixture.hpp"

using namespace mfcalib;
using namespace mfcalib::test;
namespace fs = std::filesystem;


TEST_F(CameraIo, RosCameraInfo) { expectRosValues(readCameraFile(write("ost.yaml", kRos))); }

TEST_F(CameraIo, RecognisedByContentNotName) {
  expectRosValues(readCameraFile(write("calibration.txt", kRos)));
  expectRosValues(readCameraFile(write("no_extension", kRos)));
}

TEST_F(CameraIo, RosRationalAndEquidistant) {
  std::string rational = kRos;
  rational.replace(rational.find("plumb_bob"), 9, "rational_polynomial");
  rational.replace(rational.find("cols: 5"), 7, "cols: 8");
  rational.replace(rational.find("[-0.28, 0.07, 0.0012, -0.0004, 0.01]"), 36, "[0.5, -0.25, 0.001, 0.002, 0.03, 0.6, -0.2, 0.04]");
  const CameraFile r = readCameraFile(write("rational.yaml", rational));
  EXPECT_EQ(r.camera.model, DistortionModel::kRationalPolynomial);
  expectCoeffs(r.camera, {0.5, -0.25, 0.001, 0.002, 0.03, 0.6, -0.2, 0.04});

  std::string fisheye = kRos;
  fisheye.replace(fisheye.find("plumb_bob"), 9, "equidistant");
  fisheye.replace(fisheye.find("cols: 5"), 7, "cols: 4");
  fisheye.replace(fisheye.find("[-0.28, 0.07, 0.0012, -0.0004, 0.01]"), 36, "[0.1, -0.02, 0.003, -0.0004]");
  const CameraFile f = readCameraFile(write("fisheye.yaml", fisheye));
  EXPECT_EQ(f.camera.model, DistortionModel::kEquidistant);
  expectCoeffs(f.camera, {0.1, -0.02, 0.003, -0.0004});
}

TEST_F(CameraIo, RosEmptyModelName) {
  std::string none = kRos;
  none.replace(none.find("distortion_model: plumb_bob"), 27, "distortion_model: \"\"");
  none.replace(none.find("[-0.28, 0.07, 0.0012, -0.0004, 0.01]"), 36, "[0, 0, 0, 0, 0]");
  const CameraFile f = readCameraFile(write("none.yaml", none));
  EXPECT_EQ(f.camera.model, DistortionModel::kNone);
  EXPECT_TRUE(f.camera.distortion.empty());
}

TEST_F(CameraIo, OpenCvFileStorageWrittenByOpenCv) {
  const fs::path p = dir_ / "opencv_camera.yml";
  {
    cv::FileStorage fsw(p.string(), cv::FileStorage::WRITE);
    fsw << "image_width" << 1280 << "image_height" << 1024;
    fsw << "camera_matrix" << (cv::Mat_<double>(3, 3) << 1234.5, 0, 640.25, 0, 1236.75, 511.5, 0, 0, 1);
    fsw << "distortion_coefficients" << (cv::Mat_<double>(5, 1) << -0.11, 0.09, 0.0007, -0.0011, -0.02);
  }
  ASSERT_EQ(std::ifstream(p).get(), '%');  // OpenCV's "%YAML:1.0" header, which yaml-cpp rejects
  const CameraFile f = readCameraFile(p);
  EXPECT_EQ(f.format, "opencv");
  EXPECT_TRUE(f.size_known);
  EXPECT_EQ(f.camera.width, 1280);
  EXPECT_EQ(f.camera.height, 1024);
  EXPECT_DOUBLE_EQ(f.camera.fx, 1234.5);
  EXPECT_DOUBLE_EQ(f.camera.fy, 1236.75);
  EXPECT_DOUBLE_EQ(f.camera.cx, 640.25);
  EXPECT_DOUBLE_EQ(f.camera.cy, 511.5);
  EXPECT_EQ(f.camera.model, DistortionModel::kPlumbBob);
  expectCoeffs(f.camera, {-0.11, 0.09, 0.0007, -0.0011, -0.02});
}

TEST_F(CameraIo, OpenCvFourAndEightTermsWithoutSize) {
  const std::string head =
      "%YAML:1.0\n---\n"
      "K: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 800., 0., 400.5, 0., 801., 300.5, 0., 0., 1. ]\n";
  const CameraFile four = readCameraFile(write(
      "four.yaml", head + "D: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n   data: [ -0.2, 0.05, 0.001, 0.002 ]\n"));
  EXPECT_FALSE(four.size_known);  // no image_width/height: the caller takes the size from the image
  EXPECT_EQ(four.camera.model, DistortionModel::kPlumbBob);
  expectCoeffs(four.camera, {-0.2, 0.05, 0.001, 0.002, 0.0});  // k1 k2 p1 p2 -> k3 = 0
  EXPECT_DOUBLE_EQ(four.camera.fx, 800.0);
  EXPECT_DOUBLE_EQ(four.camera.cy, 300.5);
  const CameraFile eight = readCameraFile(write(
      "eight.yaml", head + "image_width: 800\nimage_height: 600\n"
                           "D: !!opencv-matrix\n   rows: 8\n   cols: 1\n   dt: d\n"
                           "   data: [ 0.1, 0.2, 0.003, 0.004, 0.5, 0.6, 0.7, 0.8 ]\n"));
  EXPECT_TRUE(eight.size_known);
  EXPECT_EQ(eight.camera.width, 800);
  EXPECT_EQ(eight.camera.model, DistortionModel::kRationalPolynomial);
  expectCoeffs(eight.camera, {0.1, 0.2, 0.003, 0.004, 0.5, 0.6, 0.7, 0.8});
}

TEST_F(CameraIo, KalibrCamchain) {
  const std::string chain =
      "cam0:\n"
      "  T_cam_imu:\n"
      "  - [0.0148, -0.9998, 0.0041, -0.0216]\n  - [0.9998, 0.0148, 0.0257, -0.0646]\n"
      "  - [-0.0257, 0.0045, 0.9996, 0.0098]\n  - [0.0, 0.0, 0.0, 1.0]\n"
      "  camera_model: pinhole\n"
      "  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n"
      "  distortion_model: radtan\n"
      "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
      "  resolution: [752, 480]\n"
      "  rostopic: /cam0/image_raw\n"
      "cam1:\n"
      "  T_cn_cnm1:\n  - [1, 0, 0, -0.11]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n"
      "  camera_model: pinhole\n  distortion_coeffs: [0, 0, 0, 0]\n  distortion_model: radtan\n"
      "  intrinsics: [1, 1, 1, 1]\n  resolution: [752, 480]\n";
  const CameraFile f = readCameraFile(write("camchain.yaml", chain));
  EXPECT_EQ(f.format, "kalibr");
  EXPECT_EQ(f.camera.width, 752);
  EXPECT_EQ(f.camera.height, 480);
  EXPECT_DOUBLE_EQ(f.camera.fx, 458.654);
  EXPECT_DOUBLE_EQ(f.camera.fy, 457.296);
  EXPECT_DOUBLE_EQ(f.camera.cx, 367.215);
  EXPECT_DOUBLE_EQ(f.camera.cy, 248.375);
  EXPECT_EQ(f.camera.model, DistortionModel::kPlumbBob);
  expectCoeffs(f.camera, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0});
  EXPECT_FALSE(f.T_camera_lidar.has_value());  // T_cam_imu is not a LiDAR extrinsic

  std::string eq = chain;
  eq.replace(eq.find("radtan"), 6, "equidistant");
  const CameraFile e = readCameraFile(write("camchain_eq.yaml", eq));
  EXPECT_EQ(e.camera.model, DistortionModel::kEquidistant);
  expectCoeffs(e.camera, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

TEST_F(CameraIo, KittiCalibProjectsLikeP2R0Tr) {
  const std::string calib =
      "P0: 7.215377e+02 0.000000e+00 6.095593e+02 0.000000e+00 0.000000e+00 7.215377e+02 1.728540e+02 0.000000e+00 "
      "0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
      "P1: 7.215377e+02 0.000000e+00 6.095593e+02 -3.875744e+02 0.000000e+00 7.215377e+02 1.728540e+02 0.000000e+00 "
      "0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
      "P2: 7.215377e+02 0.000000e+00 6.095593e+02 4.485728e+01 0.000000e+00 7.215377e+02 1.728540e+02 2.163791e-01 "
      "0.000000e+00 0.000000e+00 1.000000e+00 2.745884e-03\n"
      "P3: 7.215377e+02 0.000000e+00 6.095593e+02 -3.395242e+02 0.000000e+00 7.215377e+02 1.728540e+02 2.199936e+00 "
      "0.000000e+00 0.000000e+00 1.000000e+00 2.729905e-03\n"
      "R0_rect: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 -4.278459e-03 7.402527e-03 "
      "4.351614e-03 9.999631e-01\n"
      "Tr_velo_to_cam: 7.533745e-03 -9.999714e-01 -6.166020e-04 -4.069766e-03 1.480249e-02 7.280733e-04 "
      "-9.998902e-01 -7.631618e-02 9.998621e-01 7.523790e-03 1.480755e-02 -2.717806e-01\n"
      "Tr_imu_to_velo: 9.999976e-01 7.553071e-04 -2.035826e-03 -8.086759e-01 -7.854027e-04 9.998898e-01 "
      "-1.482298e-02 3.195559e-01 2.024406e-03 1.482454e-02 9.998881e-01 -7.997231e-01\n";
  const CameraFile f = readCameraFile(write("000000.txt", calib));
  EXPECT_EQ(f.format, "kitti");
  EXPECT_FALSE(f.size_known);
  EXPECT_EQ(f.camera.model, DistortionModel::kNone);
  EXPECT_DOUBLE_EQ(f.camera.fx, 721.5377);
  EXPECT_DOUBLE_EQ(f.camera.fy, 721.5377);
  EXPECT_DOUBLE_EQ(f.camera.cx, 609.5593);
  EXPECT_DOUBLE_EQ(f.camera.cy, 172.854);
  ASSERT_TRUE(f.T_camera_lidar.has_value());

  // Reference: KITTI's own projection x = P2 * R0_rect * Tr_velo_to_cam * X.
  Eigen::Matrix<double, 3, 4> P2;
  P2 << 7.215377e+02, 0, 6.095593e+02, 4.485728e+01, 0, 7.215377e+02, 1.728540e+02, 2.163791e-01, 0, 0, 1,
      2.745884e-03;
  Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
  R0.topLeftCorner<3, 3>() << 9.999239e-01, 9.837760e-03, -7.445048e-03, -9.869795e-03, 9.999421e-01, -4.278459e-03,
      7.402527e-03, 4.351614e-03, 9.999631e-01;
  Tr.topRows<3>() << 7.533745e-03, -9.999714e-01, -6.166020e-04, -4.069766e-03, 1.480249e-02, 7.280733e-04,
      -9.998902e-01, -7.631618e-02, 9.998621e-01, 7.523790e-03, 1.480755e-02, -2.717806e-01;
  CameraModel cam = f.camera;
  cam.width = 1242;
  cam.height = 375;
  cam.check();
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(10, 2, -1), Eigen::Vector3d(25, -6, 0.5), Eigen::Vector3d(5, 0, -1.6)}) {
    const Eigen::Vector3d h = P2 * R0 * Tr * X.homogeneous();
    const Eigen::Vector2d expected = h.hnormalized();
    const Eigen::Vector2d got = cam.project(*f.T_camera_lidar * X);
    // KITTI's R0_rect and Tr carry 7 digits and are not exactly orthonormal; the reader makes them
    // rotations, which moves a pixel by a few 1e-5.
    EXPECT_LT((got - expected).norm(), 1e-3) << got.transpose() << " vs " << expected.transpose();
  }
  // Its rotation is R0_rect * R_velo_to_cam (the baseline of camera 2 only moves the origin).
  const Eigen::Matrix3d R = (R0 * Tr).topLeftCorner<3, 3>();
  EXPECT_LT((f.T_camera_lidar->linear() - R).norm(), 1e-5);  // up to re-orthonormalisation
}

TEST_F(CameraIo, OpenCalibJsonAndTxt) {
  const std::string json = R"({"front_camera-intrinsic": {"sensor_name": "front_camera", "param": {
      "img_dist_w": 1280, "img_dist_h": 720,
      "cam_K": {"rows": 3, "cols": 3, "type": 6, "continuous": true, "data": [[1000.5, 0, 640.5], [0, 1001.25, 360.25], [0, 0, 1]]},
      "cam_dist": {"rows": 1, "cols": 5, "type": 6, "continuous": true, "data": [[-0.3, 0.1, 0.001, -0.002, 0.05]]}}}})";
  const CameraFile j = readCameraFile(write("front_camera-intrinsic.json", json));
  EXPECT_EQ(j.format, "opencalib-json");
  EXPECT_TRUE(j.size_known);
  EXPECT_EQ(j.camera.width, 1280);
  EXPECT_EQ(j.camera.height, 720);
  EXPECT_DOUBLE_EQ(j.camera.fx, 1000.5);
  EXPECT_DOUBLE_EQ(j.camera.fy, 1001.25);
  EXPECT_DOUBLE_EQ(j.camera.cx, 640.5);
  EXPECT_DOUBLE_EQ(j.camera.cy, 360.25);
  expectCoeffs(j.camera, {-0.3, 0.1, 0.001, -0.002, 0.05});

  const CameraFile t = readCameraFile(write("calib.txt",
                                            "K: 900 0 480 0 905 270 0 0 1\n"
                                            "D: -0.05 0.01 0.0002 0.0003\n"
                                            "T: 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 -0.3\n"));
  EXPECT_EQ(t.format, "opencalib-txt");
  EXPECT_FALSE(t.size_known);
  EXPECT_DOUBLE_EQ(t.camera.fx, 900);
  EXPECT_DOUBLE_EQ(t.camera.fy, 905);
  EXPECT_DOUBLE_EQ(t.camera.cx, 480);
  EXPECT_DOUBLE_EQ(t.camera.cy, 270);
  expectCoeffs(t.camera, {-0.05, 0.01, 0.0002, 0.0003, 0.0});
  ASSERT_TRUE(t.T_camera_lidar.has_value());
  Eigen::Matrix4d expected;
  expected << 0, -1, 0, 0.1, 0, 0, -1, -0.2, 1, 0, 0, -0.3, 0, 0, 0, 1;
  EXPECT_LT((t.T_camera_lidar->matrix() - expected).norm(), 1e-12);
  // The same with Windows line ends.
  const CameraFile crlf = readCameraFile(write("calib_crlf.txt",
                                               "K: 900 0 480 0 905 270 0 0 1\r\nD: -0.05 0.01 0.0002 0.0003\r\n"
                                               "T: 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 -0.3\r\n"));
  EXPECT_DOUBLE_EQ(crlf.camera.cy, 270);
  expectCoeffs(crlf.camera, {-0.05, 0.01, 0.0002, 0.0003, 0.0});
  ASSERT_TRUE(crlf.T_camera_lidar.has_value());
  EXPECT_LT((crlf.T_camera_lidar->matrix() - expected).norm(), 1e-12);
}

TEST_F(CameraIo, CanonicalRoundTripEveryModel) {
  const std::vector<std::pair<DistortionModel, std::vector<double>>> models = {
      {DistortionModel::kNone, {}},
      {DistortionModel::kPlumbBob, {-0.1192, 0.162, 0.00073985, 0.0014, -0.0123}},
      {DistortionModel::kRationalPolynomial, {0.1, -0.2, 0.003, -0.004, 0.05, 0.6, -0.07, 0.008}},
      {DistortionModel::kEquidistant, {0.01, -0.002, 0.0003, 1.0 / 3.0e5}}};
  for (const auto& [model, coeffs] : models) {
    CameraModel c;
    c.width = 1920;
    c.height = 1200;
    c.fx = 2152.8;
    c.fy = 2155.5 + 1.0 / 3.0;  // not a short decimal: the writer must keep every digit
    c.cx = 971.3;
    c.cy = 605.9;
    c.model = model;
    c.distortion = coeffs;
    const fs::path p = dir_ / ("camera_" + distortionModelName(model) + ".yaml");
    writeCameraYaml(p, c);
    const CameraFile f = readCameraFile(p);
    EXPECT_EQ(f.format, "mfcalib");
    EXPECT_EQ(f.camera.width, 1920);
    EXPECT_EQ(f.camera.height, 1200);
    EXPECT_EQ(f.camera.fx, c.fx);
    EXPECT_EQ(f.camera.fy, c.fy);
    EXPECT_EQ(f.camera.cx, c.cx);
    EXPECT_EQ(f.camera.cy, c.cy);
    EXPECT_EQ(f.camera.model, model);
    ASSERT_EQ(f.camera.distortion.size(), coeffs.size());
    for (std::size_t i = 0; i < coeffs.size(); ++i) EXPECT_EQ(f.camera.distortion[i], coeffs[i]);
  }
  // Coefficients are named in the file, so a hand-written one reads in any order.
  const CameraFile h = readCameraFile(write("hand.yaml",
                                            "model: equidistant\nwidth: 640\nheight: 480\nfx: 300\nfy: 301\n"
                                            "cx: 320\ncy: 240\ndistortion: {k4: 0.4, k3: 0.3, k2: 0.2, k1: 0.1}\n"));
  expectCoeffs(h.camera, {0.1, 0.2, 0.3, 0.4});
}

TEST_F(CameraIo, RealRoadACalibTxt) {
  const fs::path p = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-a/calib.txt";
  if (!fs::exists(p)) GTEST_SKIP() << "real capture not found: " << p;
  const CameraFile f = readCameraFile(p);
  EXPECT_EQ(f.format, "opencalib-txt");
  EXPECT_FALSE(f.size_known);
  EXPECT_DOUBLE_EQ(f.camera.fx, 2152.8);
  EXPECT_DOUBLE_EQ(f.camera.fy, 2155.5);
  EXPECT_DOUBLE_EQ(f.camera.cx, 971.3);
  EXPECT_DOUBLE_EQ(f.camera.cy, 605.9);
  EXPECT_EQ(f.camera.model, DistortionModel::kPlumbBob);
  expectCoeffs(f.camera, {-0.1192, 0.162, 0.00073985, 0.0014, 0.0});
  ASSERT_TRUE(f.T_camera_lidar.has_value());
  const Eigen::Matrix4d T = f.T_camera_lidar->matrix();
  // The file's numbers, re-orthonormalised: equal to about 1e-5.
  EXPECT_NEAR(T(0, 0), 0.0188623, 1e-5);
  EXPECT_NEAR(T(0, 1), -0.999822, 1e-5);
  EXPECT_NEAR(T(1, 2), -0.999583, 1e-5);
  EXPECT_NEAR(T(2, 0), 0.999405, 1e-5);
  EXPECT_DOUBLE_EQ(T(0, 3), -0.0323222);
  EXPECT_DOUBLE_EQ(T(1, 3), -0.396685);
  EXPECT_DOUBLE_EQ(T(2, 3), -0.0869361);
}

TEST_F(CameraIo, RealRoadBJsonStatesWrongSize) {
  const fs::path p = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-b/center_camera-intrinsic.json";
  if (!fs::exists(p)) GTEST_SKIP() << "real capture not found: " << p;
  const CameraFile f = readCameraFile(p);
  EXPECT_EQ(f.format, "opencalib-json");
  EXPECT_TRUE(f.size_known);
  EXPECT_EQ(f.camera.width, 1920);
  EXPECT_EQ(f.camera.height, 1080);  // what the file says; the image is 1920x1200 (see test_capture)
  EXPECT_DOUBLE_EQ(f.camera.fx, 2109.75);
  EXPECT_DOUBLE_EQ(f.camera.fy, 2071.72);
  EXPECT_DOUBLE_EQ(f.camera.cx, 949.828);
  EXPECT_DOUBLE_EQ(f.camera.cy, 576.237);
  expectCoeffs(f.camera, {-0.10814499855041504, 0.1386680006980896, -0.0037975700106471777, -0.004841269925236702, 0.0});
}
