// libFuzzer target: readCameraFile, which recognises every intrinsics format by content (ROS,
// OpenCV, Kalibr, KITTI, OpenCalib JSON and txt, the canonical camera.yaml), so one target with a
// seed of each format reaches every reader. A camera it returns must pass its own check() and
// project a point without trapping.
#include "fuzz_common.hpp"
#include "structure_mutator.hpp"
#include "mfcalib/core/camera_io.hpp"

namespace {
// Keys the structure-aware mutator inserts (fuzz/structure_mutator.hpp).
const std::vector<std::string> kCameraKeys = {
    "fx", "fy", "cx", "cy", "width", "height", "model", "distortion", "format", "k1", "k2", "p1", "p2",
    "k3", "k4", "k5", "k6", "camera_matrix", "image_width", "image_height", "distortion_model",
    "distortion_coefficients", "rows", "cols", "data", "dt", "cam0", "intrinsics", "distortion_coeffs",
    "resolution", "camera_model", "param", "cam_K", "cam_dist", "img_dist_w", "img_dist_h"};
}  // namespace

MFCALIB_FUZZ_STRUCTURE_MUTATOR(mfcalib::fuzz::Kind::kText, kCameraKeys)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mfcalib;
  const auto file = fuzz::writeInput("camera.yaml", data, size);
  fuzz::expectOnlyMfcalibErrors([&] {
    CameraFile cf = readCameraFile(file);
    if (!cf.size_known) cf.camera.width = cf.camera.height = 64;
    cf.camera.check();
    bool ok = false;
    (void)cf.camera.project(Eigen::Vector3d(0.1, -0.2, 2.0), &ok);
  });
  return 0;
}
