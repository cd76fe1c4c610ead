// The built `mfcalib info` (MFCALIB_BINARY) on the real captures, as text and JSON, and on bad ones.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/capture_fixture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

using namespace mfcalib;
using namespace mfcalib::test;
namespace fs = std::filesystem;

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
