// Camera intrinsics readers on malformed inputs: each gives one mfcalib::Error naming the file and
// the problem (missing keys, wrong shapes, non-numeric values, unknown models, wrong file kinds).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/camera_io_fixture.hpp"

using namespace mfcalib;
using namespace mfcalib::test;
namespace fs = std::filesystem;

TEST_F(CameraIo, EmptyMissingAndWrongKindsOfFile) {
  expectError(write("empty.yaml", ""), "empty");
  expectError(write("blank.yaml", "  \n\n"), "empty");
  expectError(dir_ / "missing.yaml", "does not exist");
  expectError(write("json_syntax.json", "{\"a\": [1, 2,"), "JSON syntax error");
  expectError(write("yaml_syntax.yaml", "image_width: [640\nimage_height: 480\n"), "YAML syntax error");
  expectError(write("other.yaml", "hello: world\n"), "not camera intrinsics");
  expectError(write("binary.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)), "binary file, not camera intrinsics");
  expectError(write("extrinsic.yaml", "T_camera_lidar: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"),
              "an extrinsic file");
  expectError(write("x-to-y-extrinsic.json", R"({"x-to-y-extrinsic": {"param": {"sensor_calib": {}}}})"),
              "an OpenCalib extrinsic file");
}

TEST_F(CameraIo, MalformedRos) {
  std::string no_width = kRos;
  no_width.erase(0, no_width.find('\n') + 1);
  expectError(write("no_width.yaml", no_width), "image_width");

  std::string shape32 = kRos;
  shape32.replace(shape32.find("cols: 3"), 7, "cols: 2");
  shape32.replace(shape32.find("[412.5, 0, 318.25, 0, 413.75, 241.5, 0, 0, 1]"), 45, "[412.5, 0, 318.25, 0, 413.75, 241.5]");
  expectError(write("shape32.yaml", shape32), "camera_matrix must be 3x3, got 3x2");

  std::string lying = kRos;  // rows/cols say 3x3 but the data holds 6 numbers
  lying.replace(lying.find("[412.5, 0, 318.25, 0, 413.75, 241.5, 0, 0, 1]"), 45, "[412.5, 0, 318.25, 0, 413.75, 241.5]");
  expectError(write("lying.yaml", lying), "holds 6 numbers");

  std::string text = kRos;
  text.replace(text.find("412.5"), 5, "fourhundred");
  expectError(write("nonnumeric.yaml", text), "is not a number (got 'fourhundred')");

  std::string unknown = kRos;
  unknown.replace(unknown.find("plumb_bob"), 9, "division");
  expectError(write("unknown_model.yaml", unknown), "unknown distortion model 'division'");

  std::string count = kRos;
  count.replace(count.find("distortion_model: plumb_bob"), 27, "distortion_model: equidistant");
  expectError(write("count.yaml", count), "takes 4 coefficients, got 5");

  std::string negative = kRos;
  negative.replace(negative.find("412.5"), 5, "-412.5");
  expectError(write("negative_f.yaml", negative), "focal lengths must be positive");
}

TEST_F(CameraIo, MalformedOpenCalibTxtAndKitti) {
  expectError(write("skew.txt", "K: 900 5 480 0 905 270 0 0 1\nD: 0 0 0 0\n"), "skew");
  expectError(write("k_rows.txt", "K: 900 0 480 0 905 270\nD: 0 0 0 0\n"), "K must hold 9 numbers");
  expectError(write("no_d.txt", "K: 900 0 480 0 905 270 0 0 1\n"), "missing line 'D:'");
  expectError(write("six.txt", "K: 900 0 480 0 905 270 0 0 1\nD: 1 2 3 4 5 6\n"), "has 6 coefficients");
  expectError(write("bad_T.txt", "K: 900 0 480 0 905 270 0 0 1\nD: 0 0 0 0\nT: 2 0 0 0 0 1 0 0 0 0 1 0\n"),
              "not a rotation");
  expectError(write("kitti_tr.txt", "P2: 700 0 600 0 0 700 170 0 0 0 1 0\nTr_velo_to_cam: 1 0 0 0 0 1 0 0 0 0 3 0\n"),
              "Tr_velo_to_cam: upper-left 3x3 is not a rotation");
  expectError(write("kitti_short.txt", "P2: 1 0 0 0 0 1 0 0 0 0 1\n"), "P2 must hold 12 numbers");
  expectError(write("kitti_P2.txt", "P2: 700 0 600 0 0 700 170 0 0 0 2 0\n"), "not a camera matrix");
}

TEST_F(CameraIo, MalformedOpenCv) {
  const std::string cv_head = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  expectError(write("cv_nok.yml", cv_head + "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n"
                                            "   dt: d\n   data: [0, 0, 0, 0]\n"),
              "missing key 'camera_matrix'");
  expectError(write("cv_32.yml", cv_head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 2\n   dt: d\n"
                                           "   data: [500, 0, 0, 500, 0, 0]\n"),
              "camera_matrix must be 3x3, got 3x2");
  expectError(write("cv_text.yml", cv_head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                             "   data: [500, 0, 320, 0, 500, x240, 0, 0, 1]\n"),
              "camera_matrix.data[5] is not a number (got 'x240')");
  expectError(write("cv_model.yml", cv_head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                              "   data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n"
                                              "distortion_model: mei\n"),
              "unknown distortion model 'mei'");
}

TEST_F(CameraIo, MalformedKalibr) {
  expectError(write("kalibr.yaml", "cam0:\n  intrinsics: [1, 2, 3]\n  distortion_model: radtan\n"
                                   "  distortion_coeffs: [0, 0, 0, 0]\n  resolution: [640, 480]\n"),
              "cam0.intrinsics must be [fu, fv, pu, pv]");
  expectError(write("kalibr_omni.yaml", "cam0:\n  camera_model: omni\n  intrinsics: [1, 2, 3, 4, 5]\n"),
              "camera_model 'omni' is not supported");
  expectError(write("kalibr_noresolution.yaml", "cam0:\n  intrinsics: [400, 400, 320, 240]\n"
                                                "  distortion_model: radtan\n  distortion_coeffs: [0, 0, 0, 0]\n"),
              "missing key 'cam0.resolution'");
  expectError(write("kalibr_model.yaml", "cam0:\n  intrinsics: [400, 400, 320, 240]\n  distortion_model: fov\n"
                                         "  distortion_coeffs: [0.9]\n  resolution: [640, 480]\n"),
              "cam0.distortion_model 'fov' is not supported");
}

TEST_F(CameraIo, MalformedJsonAndCanonical) {
  expectError(write("json_missing.json", R"({"c-intrinsic": {"param": {"cam_K": {"rows": 3, "cols": 3,
      "data": [[1, 0, 1], [0, 1, 1], [0, 0, 1]]}}}})"),
              "missing key 'c-intrinsic.param.cam_dist'");
  expectError(write("json_K.json", R"({"c-intrinsic": {"param": {"cam_K": {"rows": 3, "cols": 2,
      "data": [[1, 0], [0, 1], [0, 0]]}, "cam_dist": {"rows": 1, "cols": 4, "data": [[0, 0, 0, 0]]}}}})"),
              "cam_K must be 3x3, got 3x2");
  expectError(write("json_text.json", R"({"c-intrinsic": {"param": {"img_dist_w": "wide", "img_dist_h": 1080,
      "cam_K": {"rows": 3, "cols": 3, "data": [[1, 0, 1], [0, 1, 1], [0, 0, 1]]},
      "cam_dist": {"rows": 1, "cols": 4, "data": [[0, 0, 0, 0]]}}}})"),
              "img_dist_w is not a number (got 'wide')");
  expectError(write("canonical_model.yaml", "model: brown_conrady\nwidth: 640\nheight: 480\nfx: 300\nfy: 301\n"
                                            "cx: 320\ncy: 240\n"),
              "unknown distortion model 'brown_conrady'");
  expectError(write("canonical_nofx.yaml", "model: none\nwidth: 640\nheight: 480\nfy: 301\ncx: 320\ncy: 240\n"),
              "missing key 'fx'");
  expectError(write("canonical_extra.yaml", "model: plumb_bob\nwidth: 640\nheight: 480\nfx: 300\nfy: 301\n"
                                            "cx: 320\ncy: 240\ndistortion: {k1: 0, k2: 0, p1: 0, p2: 0, k3: 0, k9: 1}\n"),
              "distortion.k9 is not a coefficient of plumb_bob");
  expectError(write("canonical_missing.yaml", "model: plumb_bob\nwidth: 640\nheight: 480\nfx: 300\nfy: 301\n"
                                              "cx: 320\ncy: 240\ndistortion: {k1: 0, k2: 0, p1: 0, k3: 0}\n"),
              "missing key 'distortion.p2'");
}
