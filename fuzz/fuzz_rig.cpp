// libFuzzer target: the rig YAML beside a scene (sim/src/scene/rig.cpp), with structure-aware YAML
// mutation. What it accepts must be usable: finite, rigid poses within the coordinate range.
#include <cmath>

#include "fuzz_common.hpp"
#include "scene/internal.hpp"
#include "structure_mutator.hpp"

namespace {

const std::vector<std::string> kRigKeys = {"lidar", "camera", "T_camera_lidar", "translation", "rotation_xyzw",
                                           "matrix", "frame", "cv", "gltf"};

void checkPose(const mfcalib::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  const bool ok = T.matrix().allFinite() && (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3 &&
                  R.determinant() > 0 &&
                  T.translation().cwiseAbs().maxCoeff() <= mfcalib::sim::detail::kMaxCoordinateM;
  if (!ok) {
    std::fprintf(stderr, "fuzz: the rig reader returned an unusable pose\n");
    std::abort();
  }
}

}  // namespace

MFCALIB_FUZZ_STRUCTURE_MUTATOR(mfcalib::fuzz::Kind::kText, kRigKeys)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mfcalib;
  const auto file = fuzz::writeInput("scene.rig.yaml", data, size);
  fuzz::expectOnlyMfcalibErrors([&] {
    sim::Rig rig;
    bool have_lidar = true, have_camera = false;  // as if the scene had a lidar node
    sim::detail::applyRigYaml(file, &rig, &have_lidar, &have_camera);
    checkPose(rig.T_world_lidar);
    checkPose(rig.T_world_camera);
  });
  return 0;
}
