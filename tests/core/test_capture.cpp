// Capture folders: the manifest, loadCapture()'s cross-checks (image size against the intrinsics,
// dropped points, missing intensity, an inverted extrinsic), the real captures, and `mfcalib info`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

using namespace mfcalib;
namespace fs = std::filesystem;

namespace {

const fs::path kRealA = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-a";
const fs::path kRealB = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-b";

bool contains(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines)
    if (l.find(part) != std::string::npos) return true;
  return false;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += "\n  " + l;
  return s;
}

std::string withCommas(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

// LiDAR x forward, y left, z up; camera x right, y down, z forward.
Isometry3d axesSwap() {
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

}  // namespace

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

// ---------------------------------------------------------------------------------------------
// The built `mfcalib info`.

namespace {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

CliRun runMfcalib(const std::string& args, const fs::path& tmp) {
  const fs::path out = tmp / "stdout.txt", err = tmp / "stderr.txt";
  const std::string cmd = std::string("'") + MFCALIB_BINARY + "' " + args + " >'" + out.string() + "' 2>'" +
                          err.string() + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace

TEST_F(CaptureTest, InfoOnRealCaptures) {
  ASSERT_TRUE(fs::exists(MFCALIB_BINARY)) << "build the mfcalib target first: " << MFCALIB_BINARY;
  if (!fs::exists(kRealA) || !fs::exists(kRealB)) GTEST_SKIP() << "real captures not found in " << MFCALIB_SHARED_DIR;
  // road-a: no manifest, loose files.
  PointCloudReadReport report;
  const PointCloud cloud_a = readPointCloud(kRealA / "cloud.pcd", &report);
  CliRun a = runMfcalib("info --cloud '" + (kRealA / "cloud.pcd").string() + "' --image '" + (kRealA / "image.jpg").string() +
                         "' --camera '" + (kRealA / "calib.txt").string() + "' --lidar-model spin64",
                     dir_);
  EXPECT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find(withCommas(101340 - report.dropped_non_finite) + " points"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("1920x1200, 3 channels"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("plumb_bob, 1920x1200 (size from the image)"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("fx 2152.8"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("camera file"), std::string::npos) << a.out;

  // road-b: a manifest in a temp folder with absolute paths.
  write("b/capture.yaml", "cloud: " + (kRealB / "0.pcd").string() + "\nimage: " + (kRealB / "0.png").string() +
                              "\ncamera: " + (kRealB / "center_camera-intrinsic.json").string() +
                              "\ninitial_extrinsic: " +
                              (kRealB / "top_center_lidar-to-center_camera-extrinsic.json").string() + "\n");
  CliRun b = runMfcalib("info '" + (dir_ / "b").string() + "'", dir_);
  EXPECT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("78,238 points"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("1920x1200, 3 channels"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("plumb_bob, 1920x1200 (the file says 1920x1080)"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("image is 1920x1200 but the intrinsics say 1920x1080; using the image size"), std::string::npos)
      << b.out;

  // The same as JSON.
  CliRun j = runMfcalib("info --json '" + (dir_ / "b").string() + "'", dir_);
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["cloud"]["points"].get<int>(), 78238);
  EXPECT_EQ(doc["image"]["width"].get<int>(), 1920);
  EXPECT_EQ(doc["camera"]["height"].get<int>(), 1200);
  EXPECT_EQ(doc["camera"]["stated_size"][1].get<int>(), 1080);
  EXPECT_EQ(doc["camera"]["model"].get<std::string>(), "plumb_bob");
  EXPECT_DOUBLE_EQ(doc["camera"]["fx"].get<double>(), 2109.75);
  EXPECT_EQ(doc["extrinsics"].size(), 1u);
  EXPECT_DOUBLE_EQ(doc["extrinsics"][0]["T_camera_lidar"]["translation_m"]["y"].get<double>(), -0.352079);
  ASSERT_GE(doc["warnings"].size(), 1u);
  EXPECT_NE(doc["warnings"][0].get<std::string>().find("intrinsics say 1920x1080"), std::string::npos);
}

TEST_F(CaptureTest, InfoOnBadCaptureFailsWithOneLine) {
  ASSERT_TRUE(fs::exists(MFCALIB_BINARY)) << "build the mfcalib target first: " << MFCALIB_BINARY;
  write("bad/capture.yaml", "cloud: cloud.pcd\nimage: image.png\n");  // no camera
  CliRun r = runMfcalib("info '" + (dir_ / "bad").string() + "'", dir_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
  EXPECT_NE(r.err.find("capture.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("camera"), std::string::npos) << r.err;

  writeSmallCapture();
  write("capture.yaml", "cloud: missing.pcd\nimage: image.png\ncamera: camera.yaml\n");
  r = runMfcalib("info '" + dir_.string() + "'", dir_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find("missing.pcd"), std::string::npos) << r.err;

  r = runMfcalib("info --cloud x.pcd", dir_);  // neither a folder nor all three files
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}
