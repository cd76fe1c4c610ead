// mfcalib info: what a capture holds (points, fields, image, camera model, extrinsics) and what
// looks wrong with it, or what a bag holds (topics, types, counts, durations). Thin: flags ->
// CaptureManifest -> loadCapture() -> formatCaptureSummary(), or openBag() -> formatBagInfo().
#include <iostream>
#include <memory>

#include "command.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#ifdef MFCALIB_HAVE_IMPORT
#include "import/bag.hpp"
#include "import/bag_import.hpp"
#endif

namespace {

struct InfoFlags {
  std::string capture_dir;
  std::string cloud, image, camera, extrinsic, lidar_model;
  bool json = false;
};

mfcalib::CaptureManifest manifestFromFlags(const InfoFlags& f) {
  using mfcalib::Error;
  using mfcalib::ExitCode;
  const bool loose = !f.cloud.empty() || !f.image.empty() || !f.camera.empty();
  if (!f.capture_dir.empty()) {
    if (loose || !f.extrinsic.empty() || !f.lidar_model.empty())
      throw Error("give either CAPTURE_DIR or --cloud/--image/--camera, not both", ExitCode::kUsage);
    return mfcalib::readCaptureManifest(f.capture_dir);
  }
  if (f.cloud.empty() || f.image.empty() || f.camera.empty())
    throw Error("give CAPTURE_DIR, or all of --cloud, --image and --camera", ExitCode::kUsage);
  mfcalib::CaptureManifest m;
  m.cloud = f.cloud;
  m.image = f.image;
  m.camera = f.camera;
  if (!f.extrinsic.empty()) m.initial_extrinsic = f.extrinsic;
  m.lidar_model = f.lidar_model;
  return m;
}

mfcalib::cli::RunFn setupInfo(CLI::App& sub, const mfcalib::cli::CommonFlags&) {
  auto f = std::make_shared<InfoFlags>();
  sub.add_option("capture", f->capture_dir, "Capture folder holding capture.yaml (or the capture.yaml itself), or a bag");
  sub.add_option("--cloud", f->cloud, "Point cloud (PCD, PLY, KITTI .bin), for a folder without capture.yaml");
  sub.add_option("--image", f->image, "Camera image");
  sub.add_option("--camera", f->camera, "Camera intrinsics (ROS, OpenCV, Kalibr, KITTI, OpenCalib, mfcalib)");
  sub.add_option("--extrinsic", f->extrinsic, "Initial extrinsic T_camera_lidar (canonical, 4x4 text, OpenCalib)");
  sub.add_option("--lidar-model", f->lidar_model, "LiDAR model name from the built-in table, e.g. avia");
  sub.add_flag("--json", f->json, "Print the summary as JSON");
  return [f]() {
#ifdef MFCALIB_HAVE_IMPORT
    if (!f->capture_dir.empty() && mfcalib::bag::looksLikeBag(f->capture_dir)) {
      const auto bag = mfcalib::bag::openBag(f->capture_dir);
      std::cout << (f->json ? mfcalib::bag::bagInfoJson(*bag) : mfcalib::bag::formatBagInfo(*bag));
      return 0;
    }
#endif
    const mfcalib::Capture capture = mfcalib::loadCapture(manifestFromFlags(*f));
    std::cout << (f->json ? mfcalib::captureSummaryJson(capture) : mfcalib::formatCaptureSummary(capture));
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("info", "Show what a capture holds and what looks wrong with it", 10, setupInfo);
