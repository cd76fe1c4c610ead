// Determinism (CONTRIBUTING.md: random streams derive from (seed, item index), never from thread
// scheduling): the simulator writes byte-identical captures, and the calibrator returns a
// bit-identical pose, with 1 and 2 threads and from run to run. TBB is limited with
// tbb::global_control, OpenCV with cv::setNumThreads, Ceres with solver.num_threads.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>

#include "cli_run.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/metrics.hpp"
#include "small_capture.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

// Small enough to simulate three times in a few seconds.
test::SmallCaptureOptions tinyCapture() {
  test::SmallCaptureOptions o;
  o.integration_s = 2.0;
  o.width = 480;
  o.height = 384;
  o.samples_per_pixel = 1;
  o.sub_rays = 8;
  return o;
}

// Every file of the capture that must not depend on threads (simulation.json and config.json hold
// timings and the thread count, so they are left out). The EXR files carry the time they were
// written (OIIO's DateTime attribute), so their pixels are compared instead of their bytes.
const char* kDeterministicFiles[] = {"cloud.pcd", "image.png", "camera.yaml", "ground_truth.yaml", "capture.yaml",
                                     "top_view.png"};
const char* kExrFiles[] = {"depth.exr", "object_id.exr"};

bool samePixels(const fs::path& a, const fs::path& b) {
  const ImageF x = readImageF(a), y = readImageF(b);
  return x.width == y.width && x.height == y.height && x.channels == y.channels && x.data.size() == y.data.size() &&
         std::memcmp(x.data.data(), y.data.data(), x.data.size() * sizeof(float)) == 0;
}

fs::path simulateWithThreads(const fs::path& dir, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  cv::setNumThreads(threads);
  return test::simulateSmall("office", dir, tinyCapture());
}

calib::CalibrationResult calibrateWithThreads(const fs::path& dir, const Isometry3d& T0, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  cv::setNumThreads(threads);
  calib::PipelineOptions options;
  options.calibrator.solver.num_threads = threads;
  return test::calibrateDirs({dir}, T0, options);
}

bool bitIdentical(const Isometry3d& a, const Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), sizeof(double) * 16) == 0;
}

}  // namespace

TEST(Determinism, SimulatorWritesIdenticalCapturesWithOneAndTwoThreadsAndRunToRun) {
  const fs::path work = test::freshTempDir("determinism_sim");
  const fs::path one = simulateWithThreads(work / "t1", 1);
  const fs::path two = simulateWithThreads(work / "t2", 2);
  const fs::path again = simulateWithThreads(work / "t2_again", 2);
  for (const char* name : kDeterministicFiles) {
    if (!fs::exists(one / name)) continue;  // optional outputs
    const std::string ref = readText(one / name);
    EXPECT_FALSE(ref.empty()) << name;
    EXPECT_TRUE(ref == readText(two / name)) << name << " differs between 1 and 2 threads";
    EXPECT_TRUE(ref == readText(again / name)) << name << " differs from run to run";
  }
  for (const char* name : kExrFiles) {
    ASSERT_TRUE(fs::exists(one / name)) << name;
    EXPECT_TRUE(samePixels(one / name, two / name)) << name << " differs between 1 and 2 threads";
    EXPECT_TRUE(samePixels(one / name, again / name)) << name << " differs from run to run";
  }
  EXPECT_TRUE(fs::exists(one / "cloud.pcd") && fs::exists(one / "image.png"));
  fs::remove_all(work);
}

TEST(Determinism, CalibratorReturnsABitIdenticalPoseWithOneAndTwoThreadsAndRunToRun) {
  const fs::path work = test::freshTempDir("determinism_calib");
  // The CI gates' capture size (4 s, 640x512), on which office converges: determinism of a
  // converged result is what matters.
  const fs::path dir = test::simulateSmall("office", work / "capture");
  const Isometry3d T_gt = test::groundTruth(dir);
  const Isometry3d T0 = applyPerturbation(T_gt, makePerturbation(5.0, 0.10, 7));
  const calib::CalibrationResult r1 = calibrateWithThreads(dir, T0, 1);
  const calib::CalibrationResult r1b = calibrateWithThreads(dir, T0, 1);
  const calib::CalibrationResult r2 = calibrateWithThreads(dir, T0, 2);
  const calib::CalibrationResult r2b = calibrateWithThreads(dir, T0, 2);
  for (const auto* r : {&r1b, &r2, &r2b}) {
    EXPECT_TRUE(bitIdentical(r1.T_camera_lidar, r->T_camera_lidar)) << r1.T_camera_lidar.matrix() << "\nvs\n"
                                                                    << r->T_camera_lidar.matrix();
    EXPECT_TRUE(bitIdentical(r1.T_coarse, r->T_coarse));
    EXPECT_EQ(r1.converged, r->converged);
    EXPECT_EQ(r1.failure, r->failure);
    EXPECT_EQ(r1.iterations, r->iterations);
    EXPECT_EQ(r1.solver_iterations, r->solver_iterations);
    EXPECT_EQ(r1.matches, r->matches);
    // Ceres sums the cost over its threads, so the last bits of the cost may depend on their
    // number (they do: 3310.9799132911535 vs ...526 on a 2 s capture); the pose must not.
    EXPECT_NEAR(r1.final_cost, r->final_cost, 1e-12 * std::abs(r1.final_cost));
  }
  // From run to run with the same number of threads, everything is bit-identical.
  EXPECT_EQ(std::memcmp(&r1.final_cost, &r1b.final_cost, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&r2.final_cost, &r2b.final_cost, sizeof(double)), 0);
  // Record what was compared, so that a determinism that only holds for a failed run is visible.
  std::cout << "calibration: converged " << r1.converged << " (" << r1.reason << "), " << r1.matches << " matches, "
            << poseError(r1.T_camera_lidar, T_gt).rotation_deg << " deg / "
            << poseError(r1.T_camera_lidar, T_gt).translation_cm << " cm from the truth; cost 1 vs 2 threads "
            << (std::memcmp(&r1.final_cost, &r2.final_cost, sizeof(double)) == 0 ? "bit-identical" : "differs in the last bits")
            << "\n";
  EXPECT_TRUE(r1.converged) << "the determinism of a converged run was not tested: " << r1.reason;
  fs::remove_all(work);
}
