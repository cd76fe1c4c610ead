// libFuzzer target: readExtrinsicFile (canonical YAML/JSON, OpenCalib JSON, plain matrices, KITTI
// and OpenCalib calib files, by content). What it returns must be a rigid transform.
#include <cmath>

#include "fuzz_common.hpp"
#include "structure_mutator.hpp"
#include "mfcalib/core/extrinsic_io.hpp"

namespace {
// Keys the structure-aware mutator inserts (fuzz/structure_mutator.hpp).
const std::vector<std::string> kExtrinsicKeys = {
    "T_camera_lidar", "T_lidar_camera", "translation", "quaternion", "x", "y", "z", "w", "format",
    "frames", "parent", "child", "param", "sensor_calib", "rows", "cols", "data", "sensor_name",
    "target_sensor_name"};
}  // namespace

MFCALIB_FUZZ_STRUCTURE_MUTATOR(mfcalib::fuzz::Kind::kText, kExtrinsicKeys)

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
