// Capture folders: the manifest, loadCapture()'s cross-checks (image size against the intrinsics,
// dropped points, missing intensity, an inverted extrinsic) and the real captures.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/capture_fixture.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::test;
namespace fs = std::filesystem;

TEST_F(CaptureTest, ManifestRoundTrip) {
  CaptureManifest m;
  m.dir = dir_;
  m.lidar_model = "custom";
  m.custom_beam = BeamModel{};
  m.custom_beam->divergence_vertical_deg = 0.28;
  m.custom_beam->divergence_horizontal_deg = 0.03;
  m.custom_beam->orientation_deg = 5;
  m.custom_beam->divergence_is_fwhm = false;
  m.cloud = "clouds/scan 1.pcd";           // relative, with a blank
  m.image = dir_ / "image.png";            // absolute inside the folder -> written relative
  m.camera = "/opt/rig/camera.yaml";       // absolute elsewhere -> kept absolute
  m.ground_truth = fs::path("gt.yaml");
  m.integration_time_s = 30;
  writeCaptureManifest(m);
  const CaptureManifest r = readCaptureManifest(dir_);
  EXPECT_EQ(r.dir, dir_);
  EXPECT_EQ(r.lidar_model, "custom");
  ASSERT_TRUE(r.custom_beam.has_value());
  EXPECT_DOUBLE_EQ(r.custom_beam->divergence_vertical_deg, 0.28);
  EXPECT_DOUBLE_EQ(r.custom_beam->divergence_horizontal_deg, 0.03);
  EXPECT_DOUBLE_EQ(r.custom_beam->orientation_deg, 5);
  EXPECT_FALSE(r.custom_beam->divergence_is_fwhm);
  EXPECT_EQ(r.cloud, fs::path("clouds/scan 1.pcd"));
  EXPECT_EQ(r.image, fs::path("image.png"));
  EXPECT_EQ(r.camera, fs::path("/opt/rig/camera.yaml"));
  EXPECT_EQ(r.resolve(r.image), dir_ / "image.png");
  EXPECT_EQ(r.resolve(r.camera), fs::path("/opt/rig/camera.yaml"));
  EXPECT_FALSE(r.initial_extrinsic.has_value());
  ASSERT_TRUE(r.ground_truth.has_value());
  EXPECT_EQ(*r.ground_truth, fs::path("gt.yaml"));
  ASSERT_TRUE(r.integration_time_s.has_value());
  EXPECT_DOUBLE_EQ(*r.integration_time_s, 30);
  EXPECT_TRUE(r.unknown_keys.empty());
  // The manifest file itself may be given instead of the folder.
  EXPECT_EQ(readCaptureManifest(dir_ / "capture.yaml").cloud, r.cloud);
}

TEST_F(CaptureTest, ManifestErrorsNameTheFile) {
  auto expectError = [&](const std::string& text, const std::string& problem) {
    write("capture.yaml", text);
    try {
      readCaptureManifest(dir_);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("capture.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << "expected '" << problem << "' in: " << what;
    }
  };
  expectError("", "empty");
  expectError("cloud: a.pcd\nimage: b.png\n", "missing key 'camera'");
  expectError("format: mfcalib-capture/2\ncloud: a.pcd\nimage: b.png\ncamera: c.yaml\n", "not mfcalib-capture/1");
  expectError("lidar_model: custom\ncloud: a.pcd\nimage: b.png\ncamera: c.yaml\n", "no beam");
  expectError("lidar_model: custom\nbeam: {divergence_vertical_deg: 0.2}\ncloud: a\nimage: b\ncamera: c\n",
              "missing key 'beam.divergence_horizontal_deg'");
  expectError("cloud: [a.pcd]\nimage: b.png\ncamera: c.yaml\n", "cloud must be a text value");
  expectError("integration_time_s: long\ncloud: a\nimage: b\ncamera: c\n", "integration_time_s is not a number");
  expectError("- just\n- a list\n", "expected a map");
  EXPECT_THROW(readCaptureManifest(dir_ / "nowhere"), Error);

  write("capture.yaml", "cloud: a.pcd\nimage: b.png\ncamera: c.yaml\nintial_extrinsic: i.yaml\n");
  EXPECT_EQ(readCaptureManifest(dir_).unknown_keys, std::vector<std::string>{"intial_extrinsic"});
}

TEST_F(CaptureTest, LoadSmallCaptureAndItsWarnings) {
  writeSmallCapture();
  CaptureManifest m = smallManifest();
  m.unknown_keys = {"intial_extrinsic"};
  const Capture c = loadCapture(m);
  EXPECT_EQ(c.cloud.size(), points_);
  EXPECT_EQ(c.points_in_file, points_ + 3);
  EXPECT_EQ(c.dropped_non_finite, 3u);
  EXPECT_EQ(c.cloud_fields, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(c.image_width, 640);
  EXPECT_EQ(c.image_height, 480);
  EXPECT_EQ(c.image_channels, 1);
  EXPECT_EQ(c.camera.format, "mfcalib");
  EXPECT_FALSE(c.lidar_description.empty());
  EXPECT_TRUE(contains(c.warnings, "dropped 3 of " + std::to_string(points_ + 3) + " points")) << joined(c.warnings);
  EXPECT_TRUE(contains(c.warnings, "no intensity")) << joined(c.warnings);
  EXPECT_TRUE(contains(c.warnings, "unknown key 'intial_extrinsic'")) << joined(c.warnings);
  EXPECT_FALSE(contains(c.warnings, "image is")) << joined(c.warnings);
  ASSERT_EQ(c.extrinsic_views.size(), 1u);
  EXPECT_EQ(c.extrinsic_views[0].source, "initial");
  // The wall spans +-3 m x +-1.5 m at 10 m: +-150 x +-75 px around the centre, all inside.
  EXPECT_EQ(c.extrinsic_views[0].points_in_image, points_);
  EXPECT_EQ(c.warnings.size(), 3u) << joined(c.warnings);
}

TEST_F(CaptureTest, InvertedExtrinsicIsNoticed) {
  writeSmallCapture();
  Extrinsic wrong;
  wrong.T_camera_lidar = axesSwap().inverse();  // the file holds T_lidar_camera
  writeExtrinsicFile(dir_ / "ground_truth.yaml", wrong);
  CaptureManifest m = smallManifest();
  m.ground_truth = fs::path("ground_truth.yaml");
  const Capture c = loadCapture(m);
  ASSERT_EQ(c.extrinsic_views.size(), 2u);
  EXPECT_EQ(c.extrinsic_views[1].points_in_image, 0u);
  EXPECT_TRUE(contains(c.warnings, "with the ground truth extrinsic only 0 of")) << joined(c.warnings);
  EXPECT_TRUE(contains(c.warnings, "ground_truth.yaml may hold T_lidar_camera instead of T_camera_lidar"))
      << joined(c.warnings);
  EXPECT_FALSE(contains(c.warnings, "with the initial extrinsic")) << joined(c.warnings);
  EXPECT_TRUE(contains(c.notes, "the ground truth extrinsic is")) << joined(c.notes);
}

TEST_F(CaptureTest, ImageSizeDisagreesWithIntrinsics) {
  // Cropped image: the principal point fits the stated 640x480, not the 640x400 image.
  writeSmallCapture(640, 400);
  Capture c = loadCapture(smallManifest(), CaptureLoadOptions{false});
  EXPECT_TRUE(c.cloud.empty());  // load_cloud = false
  EXPECT_TRUE(contains(c.warnings, "image is 640x400 but the intrinsics say 640x480; using the image size"))
      << joined(c.warnings);
  EXPECT_TRUE(contains(c.warnings, "fits the stated size")) << joined(c.warnings);
  EXPECT_EQ(c.camera.camera.height, 400);
  EXPECT_EQ(c.camera_stated_height, 480);
  // Scaled image: say that the intrinsics would need scaling.
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  writeSmallCapture(320, 240);
  c = loadCapture(smallManifest(), CaptureLoadOptions{false});
  EXPECT_TRUE(contains(c.warnings, "scaled by 0.500")) << joined(c.warnings);
  EXPECT_TRUE(contains(c.warnings, "outside the 320x240 image")) << joined(c.warnings);
}

TEST_F(CaptureTest, SizeFromImageWhenTheFormatHasNone) {
  writeSmallCapture();
  write("calib.txt", "K: 500 0 319.5 0 500 239.5 0 0 1\nD: 0.01 0 0 0\nT: 0 -1 0 0.05 0 0 -1 -0.1 1 0 0 0.02\n");
  CaptureManifest m = smallManifest();
  m.camera = "calib.txt";
  m.initial_extrinsic.reset();
  const Capture c = loadCapture(m);
  EXPECT_EQ(c.camera.camera.width, 640);
  EXPECT_EQ(c.camera.camera.height, 480);
  EXPECT_GT(c.camera.camera.max_valid_radius, 0.0);  // check() ran
  EXPECT_TRUE(contains(c.notes, "calib.txt does not state the image size; using the image's 640x480")) << joined(c.notes);
  ASSERT_EQ(c.extrinsic_views.size(), 1u);
  EXPECT_EQ(c.extrinsic_views[0].source, "camera file");
  EXPECT_EQ(c.extrinsic_views[0].points_in_image, points_);
}

TEST_F(CaptureTest, CaptureWithoutImage) {
  writeSmallCapture();
  CaptureManifest m = smallManifest();
  m.image.clear();  // a LiDAR-only simulation
  writeCaptureManifest(m);
  const CaptureManifest r = readCaptureManifest(dir_);
  EXPECT_TRUE(r.image.empty());
  const Capture c = loadCapture(r);
  EXPECT_EQ(c.image_width, 0);
  EXPECT_EQ(c.camera.camera.width, 640);  // from camera.yaml
  EXPECT_TRUE(contains(c.warnings, "no image")) << joined(c.warnings);
  EXPECT_NE(formatCaptureSummary(c).find("image       none"), std::string::npos);
  // Without an image, a camera file without a size cannot be completed.
  write("calib.txt", "K: 500 0 319.5 0 500 239.5 0 0 1\nD: 0 0 0 0\n");
  m.camera = "calib.txt";
  EXPECT_THROW(loadCapture(m), Error);
}

TEST_F(CaptureTest, MissingFilesAndBadModelThrow) {
  writeSmallCapture();
  CaptureManifest m = smallManifest();
  m.cloud = "absent.pcd";
  try {
    loadCapture(m);
    ADD_FAILURE() << "no error for a missing cloud";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.pcd"), std::string::npos) << e.what();
  }
  m = smallManifest();
  m.lidar_model = "velodyne-9000";
  EXPECT_THROW(loadCapture(m), Error);
  m = smallManifest();
  write("camera.yaml", "model: plumb_bob\nwidth: 640\n");
  try {
    loadCapture(m);
    ADD_FAILURE() << "no error for a broken camera file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera.yaml"), std::string::npos) << e.what();
  }
}

TEST_F(CaptureTest, RealRoadBSizeMismatch) {
  if (!fs::exists(kRealB)) GTEST_SKIP() << "real capture not found: " << kRealB;
  // The manifest lives elsewhere and points at the shared files with absolute paths.
  write("capture.yaml", "format: mfcalib-capture/1\nlidar_model: spin64\ncloud: " + (kRealB / "0.pcd").string() +
                            "\nimage: " + (kRealB / "0.png").string() +
                            "\ncamera: " + (kRealB / "center_camera-intrinsic.json").string() +
                            "\ninitial_extrinsic: " +
                            (kRealB / "top_center_lidar-to-center_camera-extrinsic.json").string() + "\n");
  const Capture c = loadCapture(readCaptureManifest(dir_));
  EXPECT_EQ(c.cloud.size(), 78238u);
  EXPECT_EQ(c.dropped_non_finite, 0u);
  EXPECT_EQ(c.image_width, 1920);
  EXPECT_EQ(c.image_height, 1200);
  EXPECT_EQ(c.camera_stated_width, 1920);
  EXPECT_EQ(c.camera_stated_height, 1080);
  EXPECT_EQ(c.camera.camera.height, 1200);
  EXPECT_TRUE(contains(c.warnings, "image is 1920x1200 but the intrinsics say 1920x1080; using the image size"))
      << joined(c.warnings);
  EXPECT_TRUE(contains(c.warnings, "fits the real image")) << joined(c.warnings);
  ASSERT_EQ(c.extrinsic_views.size(), 1u);
  // The owner's extrinsic sees a good part of the sweep (a 360-degree LiDAR, a 48-degree camera).
  EXPECT_GT(c.extrinsic_views[0].points_in_image, c.cloud.size() / 20);
}

TEST_F(CaptureTest, RealRoadASizeFromImage) {
  if (!fs::exists(kRealA)) GTEST_SKIP() << "real capture not found: " << kRealA;
  write("capture.yaml", "cloud: " + (kRealA / "cloud.pcd").string() + "\nimage: " + (kRealA / "image.jpg").string() +
                            "\ncamera: " + (kRealA / "calib.txt").string() + "\n");
  const Capture c = loadCapture(readCaptureManifest(dir_));
  EXPECT_EQ(c.points_in_file, 101340u);
  EXPECT_EQ(c.cloud.size() + c.dropped_non_finite, 101340u);
  EXPECT_EQ(c.cloud_fields, (std::vector<std::string>{"x", "y", "z", "intensity", "ring", "timestamp"}));
  EXPECT_TRUE(c.cloud.hasIntensity());
  EXPECT_EQ(c.camera.camera.width, 1920);
  EXPECT_EQ(c.camera.camera.height, 1200);
  EXPECT_TRUE(contains(c.notes, "does not state the image size")) << joined(c.notes);
  EXPECT_FALSE(contains(c.warnings, "image is")) << joined(c.warnings);
  ASSERT_EQ(c.extrinsic_views.size(), 1u);
  EXPECT_EQ(c.extrinsic_views[0].source, "camera file");
  EXPECT_GT(c.extrinsic_views[0].points_in_image, c.cloud.size() / 20);
}
