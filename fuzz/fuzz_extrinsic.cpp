// libFuzzer target: readExtrinsicFile (canonical YAML/JSON, OpenCalib JSON, plain matrices, KITTI
// and OpenCalib calib files, by content). What it returns must be a rigid transform.
#include <cmath>

#include "fuzz_common.hpp"
#include "mfcalib/core/extrinsic_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mfcalib;
  const auto file = fuzz::writeInput("extrinsic.yaml", data, size);
  fuzz::expectOnlyMfcalibErrors([&] {
    const Extrinsic e = readExtrinsicFile(file);
    const Eigen::Matrix3d R = e.T_camera_lidar.linear();
    const bool rigid = e.T_camera_lidar.matrix().allFinite() &&
                       (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3 && R.determinant() > 0;
    if (!rigid) {
      std::fprintf(stderr, "fuzz: readExtrinsicFile returned a transform that is not rigid\n");
      std::abort();
    }
    (void)toUrdfJoint(e);
    (void)toKittiLine(e);
  });
  return 0;
}
