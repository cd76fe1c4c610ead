#pragma once
// Small simulated captures for the hardening tests (short scan, reduced camera, few sub-rays, so a
// capture takes seconds) and one calibration of loaded captures through the library pipeline.
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/simulate.hpp"

namespace mfcalib::test {

struct SmallCaptureOptions {
  double integration_s = 4.0;  ///< seconds of Avia scan (the CI gates use 4 s)
  int width = 640, height = 512;
  int samples_per_pixel = 4;
  int sub_rays = 16;
  std::uint64_t seed = 1;
};

/// Simulates bundled scene `scene` (scenes/NAME.glb) into `dir`; returns dir.
inline std::filesystem::path simulateSmall(const std::string& scene, const std::filesystem::path& dir,
                                           const SmallCaptureOptions& o = {}) {
  sim::SimulateOptions so;
  so.scene = std::filesystem::path(MFCALIB_SOURCE_DIR) / "scenes" / (scene + ".glb");
  so.output_dir = dir;
  so.lidar_model = "avia";
  so.lidar.integration_time_s = o.integration_s;
  so.lidar.sub_rays = o.sub_rays;
  so.lidar.seed = o.seed;
  so.camera.width = o.width;
  so.camera.height = o.height;
  so.render.samples_per_pixel = o.samples_per_pixel;
  so.render.seed = o.seed;
  sim::simulateCapture(so);
  return dir;
}

/// Loads the capture folders as `mfcalib calibrate` does and runs the pipeline from T0.
inline calib::CalibrationResult calibrateDirs(const std::vector<std::filesystem::path>& dirs, const Isometry3d& T0,
                                              const calib::PipelineOptions& options = {}) {
  std::vector<Capture> captures;
  for (const auto& d : dirs) captures.push_back(loadCapture(readCaptureManifest(d), calib::pipelineLoadOptions(options)));
  return calib::runPipeline(captures, T0, options).result;
}

inline Isometry3d groundTruth(const std::filesystem::path& dir) {
  const Capture c = loadCapture(readCaptureManifest(dir), CaptureLoadOptions{false});
  if (!c.ground_truth) throw Error(dir, "no ground truth");
  return c.ground_truth->T_camera_lidar;
}

}  // namespace mfcalib::test
