// The import's end-to-end check: a simulated capture is recorded into a ROS 1 and a ROS 2 bag (a
// Livox CustomMsg and a PointCloud2 stream of its points, its image as Image and as
// CompressedImage, its intrinsics as CameraInfo); each bag imports into capture folders that
// calibrate to exactly the result of the same data given as PCD + PNG.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "import/bag_import.hpp"
#include "mfcalib/calib/io/result_json.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/simulate.hpp"
#include "synthetic_rig.hpp"

using namespace mfcalib;
using namespace testbag;
namespace fs = std::filesystem;

namespace {

struct Recording {
  fs::path dir = tempDir("calibrates");
  fs::path reference = dir / "reference";
  RigStreams streams;
  Isometry3d T_gt;
  Recording() {
    // 2 s of Avia on the office scene at 640 x 512: small, and it calibrates (docs/validation.md).
    sim::SimulateOptions so;
    so.scene = fs::path(MFCALIB_SOURCE_DIR) / "scenes" / "office.glb";
    so.output_dir = dir / "sim";
    so.lidar.integration_time_s = 2.0;
    so.lidar.sub_rays = 4;
    so.lidar.edge_sub_rays = 0;
    so.camera.width = 640;
    so.camera.height = 512;
    so.render.samples_per_pixel = 1;
    so.write_object_id = false;
    sim::simulateCapture(so);
    PointCloudReadOptions ro;
    ro.fields = std::vector<std::string>{"intensity", "channel", "time"};
    const PointCloud cloud = readPointCloud(so.output_dir / "cloud.pcd", ro);
    streams = makeStreams(cloud, readImage8(so.output_dir / "image.png"), fileBytes(so.output_dir / "image.png"),
                          readCameraFile(so.output_dir / "camera.yaml").camera, kT0);
    T_gt = readExtrinsicFile(so.output_dir / "ground_truth.yaml").T_camera_lidar;
    // The same data as a user would export it by hand: x y z intensity, the PNG, the intrinsics.
    fs::create_directories(reference);
    writePcd(reference / "cloud.pcd", streams.concatenated());
    fs::copy_file(so.output_dir / "image.png", reference / "image.png");
    fs::copy_file(so.output_dir / "camera.yaml", reference / "camera.yaml");
    CaptureManifest m;
    m.dir = reference;
    m.lidar_model = "avia";
    m.cloud = "cloud.pcd";
    m.image = "image.png";
    m.camera = "camera.yaml";
    writeCaptureManifest(m);
  }
};

const Recording& rec() {
  static Recording r;
  return r;
}

// result.json's content without what names the run rather than describes it.
nlohmann::json calibrate(const fs::path& capture, const Isometry3d& T0) {
  const calib::PipelineOptions o;
  const std::vector<Capture> captures{loadCapture(readCaptureManifest(capture), calib::pipelineLoadOptions(o))};
  nlohmann::json j = nlohmann::json::parse(calib::resultToJson(calib::runPipeline(captures, T0, o).result));
  j.erase("captures");
  j.erase("timings_s");
  j["verdict_profile"].erase("reason");  // names the capture folder; the profile itself is compared
  return j;
}

Isometry3d T0() { return applyPerturbation(rec().T_gt, makePerturbation(5.0, 0.10, 3)); }

const nlohmann::json& referenceResult() {
  static const nlohmann::json j = calibrate(rec().reference, T0());
  return j;
}

void expectSameResult(const fs::path& bag, const std::string& lidar, const std::string& image, const std::string& name) {
  bag::ImportOptions o;
  o.lidar_topic = lidar;
  o.image_topic = image;
  o.seconds = 3.0;  // the whole 2 s recording
  const fs::path out = rec().dir / name;
  const auto r = bag::importBag(bag, out, o);
  EXPECT_EQ(r.lidar_model, "avia") << r.lidar_model_reason;
  EXPECT_NEAR(r.integration_s, 2.0, 1e-9);
  EXPECT_EQ(readPointCloud(out / "cloud.pcd").points, readPointCloud(rec().reference / "cloud.pcd").points);
  const nlohmann::json got = calibrate(out, T0());
  EXPECT_EQ(got, referenceResult()) << name << ": the import calibrates differently from the PCD + PNG";
}

}  // namespace

// One test: each TEST runs in its own process under ctest, and the recording (a simulation and the
// reference calibration) is the expensive part.
TEST(ImportCalibrates, Ros1AndRos2BagsCalibrateLikePcdAndPng) {
  const auto& j = referenceResult();
  ASSERT_TRUE(j.at("converged").get<bool>()) << j.at("reason");
  Isometry3d T = Isometry3d::Identity();
  const auto& m = j.at("extrinsic").at("T_camera_lidar");
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m.at(r).at(c).get<double>();
  const PoseError e = poseError(T, rec().T_gt);
  EXPECT_LT(e.rotation_deg, 0.3);
  EXPECT_LT(e.translation_cm, 3.0);

  const Topics tp;
  const fs::path ros2 = rec().dir / "rig_ros2";
  writeRos2(ros2, rec().streams);
  expectSameResult(ros2, tp.custom, tp.image, "ros2_custom_image");
  expectSameResult(ros2, tp.points, tp.compressed, "ros2_points_compressed");
#ifdef MFCALIB_HAVE_ROSBAG
  const fs::path ros1 = rec().dir / "rig.bag";
  writeRos1(ros1, rec().streams, rosbag::compression::LZ4);
  expectSameResult(ros1, tp.custom, tp.image, "ros1_custom_image");
  expectSameResult(ros1, tp.points, tp.compressed, "ros1_points_compressed");
#endif
}
