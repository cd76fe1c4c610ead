// `mfcalib calibrate` on bad input: each case gets its clear message and exit code, and a run that
// fails never leaves an extrinsic file. The cases are edits of one small simulated capture (one
// sweep of a spinning LiDAR over the bundled street, made once by `mfcalib simulate`), so they need
// no shared data.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/core/se3.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

const fs::path kWork = fs::temp_directory_path() / ("mfcalib_test_calibrate_cli_" + std::to_string(::getpid()));
const fs::path kBase = kWork / "base";

// The base capture: one 0.1 s sweep of spin64 over the street scene, a 960x600 camera.
void simulateBase() {
  if (fs::exists(kBase / "capture.yaml")) return;
  const std::string cmd = std::string(MFCALIB_BINARY) + " simulate " + MFCALIB_SOURCE_DIR + "/scenes/street.glb -q -o " +
                          kBase.string() + " --lidar spin64 --time 0.1 --sub-rays 8 --edge-sub-rays 8 --width 960 " +
                          "--height 600 --spp 2 > " + (kWork / "simulate.log").string() + " 2>&1";
  fs::create_directories(kWork);
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << readText(kWork / "simulate.log");
}

struct Edits {
  std::function<void(PointCloud&)> cloud;
  std::function<void(Image8&)> image;
  std::function<void(CameraModel&)> camera;
  std::function<void(Isometry3d&)> initial;
  bool write_initial = true;
};

fs::path makeCapture(const std::string& name, const Edits& e) {
  const fs::path dir = kWork / name;
  fs::create_directories(dir);
  PointCloud cloud = readPointCloud(kBase / "cloud.pcd");
  if (e.cloud) e.cloud(cloud);
  writePcd(dir / "cloud.pcd", cloud);
  Image8 image = readImage8(kBase / "image.png");
  if (e.image) e.image(image);
  writeImage8(dir / "image.png", image);
  CameraFile cf = readCameraFile(kBase / "camera.yaml");
  if (e.camera) e.camera(cf.camera);
  cf.camera.check();
  writeCameraYaml(dir / "camera.yaml", cf.camera);
  std::string manifest = "format: mfcalib-capture/1\nlidar_model: spin64\ncloud: cloud.pcd\nimage: image.png\ncamera: camera.yaml\n";
  if (e.write_initial) {
    Extrinsic x;
    x.T_camera_lidar = readExtrinsicFile(kBase / "ground_truth.yaml").T_camera_lidar;
    if (e.initial) e.initial(x.T_camera_lidar);
    writeExtrinsicFile(dir / "initial.yaml", x);
    manifest += "initial_extrinsic: initial.yaml\n";
  }
  writeTextAtomic(dir / "capture.yaml", manifest);
  return dir;
}

struct CliRun {
  int code = -1;
  std::string output;
  fs::path out;
};

CliRun calibrate(const fs::path& capture, const std::string& extra = "", bool pictures = false) {
  CliRun r;
  r.out = capture.parent_path() / (capture.filename().string() + "_out");
  const fs::path log = capture.parent_path() / (capture.filename().string() + ".log");
  const std::string cmd = std::string(MFCALIB_BINARY) + " calibrate " + capture.string() + " -o " + r.out.string() +
                          (pictures ? " " : " --no-pictures ") + extra + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = readText(log);
  return r;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override { simulateBase(); }
};

}  // namespace

TEST_F(CalibrateCli, EmptyCloudIsAnInputError) {
  const CliRun r = calibrate(makeCapture("empty", {[](PointCloud& c) { c = c.select({}); }, {}, {}, {}}));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "cloud")) << r.output;
  EXPECT_FALSE(fs::exists(r.out / "extrinsic.yaml"));
}

TEST_F(CalibrateCli, NoIntensitySwitchesIntensityEdgesOffAndStillRuns) {
  const CliRun r = calibrate(makeCapture("nointensity", {[](PointCloud& c) { c.intensity.clear(); }, {}, {}, {}}));
  EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "no intensity")) << r.output;
  EXPECT_TRUE(fs::exists(r.out / "result.json"));
  EXPECT_TRUE(contains(readText(r.out / "result.json"), "\"intensity\""));
}

// The pictures include the LiDAR edge points as matched, for checks outside the calibrator
// (scripts/paint-line-offsets.py): one point per used edge point, its type in `edge_type`.
TEST_F(CalibrateCli, PicturesIncludeTheEdgePointsWithTheirTypes) {
  const CliRun r = calibrate(makeCapture("pictures", {}), "", true);
  ASSERT_TRUE(r.code == 0 || r.code == 3) << r.output;
  ASSERT_TRUE(fs::exists(r.out / "lidar_edges.pcd")) << r.output;
  const PointCloud edges = readPointCloud(r.out / "lidar_edges.pcd");
  const PointField* type = nullptr;
  for (const auto& f : edges.fields)
    if (f.name == "edge_type") type = &f;
  ASSERT_NE(type, nullptr);
  std::array<std::size_t, 3> count{};
  for (double t : type->values) {
    ASSERT_TRUE(t == 0.0 || t == 1.0 || t == 2.0) << t;
    ++count[static_cast<std::size_t>(t)];
  }
  const nlohmann::json j = nlohmann::json::parse(readText(r.out / "result.json"));
  const char* names[] = {"depth_continuous", "depth_discontinuous", "intensity"};
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_EQ(count[k], j["edge_types"][names[k]]["used_points"].get<std::size_t>()) << names[k];
  EXPECT_GT(count[1], 0u);
  EXPECT_GT(count[2], 0u);
}

TEST_F(CalibrateCli, CloudOutsideTheViewIsReportedNotCalibrated) {
  const CliRun r = calibrate(makeCapture("outside", {{}, {}, {}, [](Isometry3d& T) {
    // A 360-degree sweep is seen whatever the rotation: move the camera 1 km ahead, so every point is behind it.
    T = makeIsometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -1000)) * T;
  }}));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "not_visible")) << r.output;
  EXPECT_TRUE(contains(readText(r.out / "result.json"), "\"converged\": false"));
  EXPECT_FALSE(fs::exists(r.out / "extrinsic.yaml"));
}

TEST_F(CalibrateCli, OneColourImageHasNoEdges) {
  const CliRun r = calibrate(makeCapture("grey", {{}, [](Image8& im) { std::fill(im.data.begin(), im.data.end(), 128); }, {}, {}}));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "too_few_edges")) << r.output;
  EXPECT_TRUE(contains(r.output, "image")) << r.output;
  EXPECT_FALSE(fs::exists(r.out / "extrinsic.yaml"));
}

TEST_F(CalibrateCli, NanPointsAreDroppedWithAWarning) {
  const CliRun r = calibrate(makeCapture("nan", {[](PointCloud& c) {
    for (std::size_t i = 0; i < c.size(); i += 10) c.points[i].x() = std::nanf("");
  }, {}, {}, {}}));
  EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "NaN")) << r.output;
  EXPECT_TRUE(fs::exists(r.out / "result.json"));
}

TEST_F(CalibrateCli, CameraModelOfAnotherSizeIsAnInputError) {
  // Intrinsics of a 640x400 camera (the true ones scaled by 2/3) for the 960x600 image.
  const CliRun r = calibrate(makeCapture("wrongsize", {{}, {}, [](CameraModel& k) {
    k.width = 640;
    k.height = 400;
    k.fx *= 2.0 / 3.0;
    k.fy *= 2.0 / 3.0;
    k.cx *= 2.0 / 3.0;
    k.cy *= 2.0 / 3.0;
  }, {}}));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "640x400")) << r.output;
  EXPECT_TRUE(contains(r.output, "960x600")) << r.output;
}

TEST_F(CalibrateCli, MissingInitialGuessIsAUsageError) {
  Edits e;
  e.write_initial = false;
  const CliRun r = calibrate(makeCapture("noinitial", e));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--initial")) << r.output;
  const CliRun bad = calibrate(makeCapture("badedges", {}), "--edges dc,xyz");
  EXPECT_NE(bad.code, 0);
  EXPECT_TRUE(contains(bad.output, "xyz")) << bad.output;
}

// One sweep of spin64 (its manifest names no integration time: the point count tells) gets the
// single-sweep verdict profile, said in the progress and in result.json; the configuration can
// force the default bounds.
TEST_F(CalibrateCli, TheVerdictProfileIsChosenFromTheCaptureAndCanBeForced) {
  const fs::path cap = makeCapture("profile", {});
  const CliRun r = calibrate(cap);
  EXPECT_TRUE(r.code == 0 || r.code == 3) << r.output;
  EXPECT_TRUE(contains(r.output, "verdict profile: single_sweep (from the captures: profile: spin64, no integration time: "))
      << r.output;
  const nlohmann::json j = nlohmann::json::parse(readText(r.out / "result.json"));
  EXPECT_EQ(j["verdict_profile"]["profile"], "single_sweep");
  EXPECT_EQ(j["verdict_profile"]["chosen"], "from the captures");
  EXPECT_EQ(j["options"]["fine"]["min_matches"].get<int>(), 40);
  EXPECT_EQ(j["options"]["verdict"]["max_sigma_translation_cm"].get<double>(), 5.0);

  writeTextAtomic(kWork / "strict.yaml", "verdict_profile: {choice: accumulated}\nverdict: {max_rms_residual_px: 3.5}\n");
  const CliRun s = calibrate(cap, "--config " + (kWork / "strict.yaml").string());
  EXPECT_TRUE(contains(s.output, "verdict profile: accumulated (verdict_profile.choice says accumulated)")) << s.output;
  const nlohmann::json k = nlohmann::json::parse(readText(s.out / "result.json"));
  EXPECT_EQ(k["verdict_profile"]["profile"], "accumulated");
  EXPECT_EQ(k["verdict_profile"]["chosen"], "by verdict_profile.choice");
  EXPECT_EQ(k["options"]["fine"]["min_matches"].get<int>(), 100);
  EXPECT_EQ(k["options"]["verdict"]["max_rms_residual_px"].get<double>(), 3.5);
}

// A calibration of a capture with a plain PNG (8-bit RGB, what the simulator writes) decodes it
// with core's own decoder and never loads the image-codec module (OpenImageIO and OpenCV's
// imgcodecs, about 260 shared libraries and 0.3 s of start-up); the pictures do load it.
TEST_F(CalibrateCli, ACalibrationWithoutPicturesLoadsNoImageCodecLibrary) {
  const fs::path cap = makeCapture("nocodecs", {});
  for (const bool pictures : {false, true}) {
    const fs::path trace = kWork / (pictures ? "ld-pictures.txt" : "ld-nopictures.txt");
    fs::remove(trace);
    ::setenv("LD_DEBUG", "files", 1);
    ::setenv("LD_DEBUG_OUTPUT", trace.c_str(), 1);
    const CliRun r = calibrate(cap, "", pictures);
    ::unsetenv("LD_DEBUG");
    ::unsetenv("LD_DEBUG_OUTPUT");
    ASSERT_TRUE(r.code == 0 || r.code == 3) << r.output;
    std::string loaded;  // the dynamic loader writes LD_DEBUG_OUTPUT.<pid>
    for (const auto& e : fs::directory_iterator(kWork))
      if (e.path().filename().string().rfind(trace.filename().string(), 0) == 0) loaded += readText(e.path());
    ASSERT_FALSE(loaded.empty()) << "no loader trace in " << kWork;
    EXPECT_EQ(contains(loaded, "libmfcalib_codecs.so"), pictures) << (pictures ? "pictures" : "no pictures");
    EXPECT_EQ(contains(loaded, "libOpenImageIO"), pictures) << (pictures ? "pictures" : "no pictures");
  }
}
