// libFuzzer target: readCameraFile, which recognises every intrinsics format by content (ROS,
// OpenCV, Kalibr, KITTI, OpenCalib JSON and txt, the canonical camera.yaml), so one target with a
// seed of each format reaches every reader. A camera it returns must pass its own check() and
// project a point without trapping.
#include "fuzz_common.hpp"
#include "mfcalib/core/camera_io.hpp"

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
