// The calibrator on the shared real captures (docs/real-data.md): single sweeps of a 64-ring spinning
// LiDAR, with the owner's reference extrinsic. Today no run on them converges (the accuracy
// target is not met), so what is asserted is honesty: from a perturbed start the calibrator either
// says "not converged" with a reason, or converges within the bound of 0.5 deg / 10 cm of the
// reference; it never returns its start as a result. Skipped when ../shared is absent.
#include <gtest/gtest.h>

#include <filesystem>

#include "mfcalib/calib/calibrator_config.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/metrics.hpp"

using namespace mfcalib;
namespace fs = std::filesystem;

namespace {

void expectHonest(const std::string& name, std::uint64_t seed) {
  const fs::path dir = fs::path(MFCALIB_SOURCE_DIR) / "scenes/real" / name;
  const fs::path data = fs::path(MFCALIB_SHARED_DIR) / "data/real";
  if (!fs::exists(data)) GTEST_SKIP() << "shared real captures not found in " << data;
  calib::PipelineOptions o;
  calib::applyCalibratorConfigFile(fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/config.yaml", &o.calibrator);
  const Capture c = loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(o));
  ASSERT_TRUE(c.ground_truth.has_value()) << "the manifest names the reference as ground_truth";
  const Isometry3d T_ref = c.ground_truth->T_camera_lidar;
  const Isometry3d T0 = applyPerturbation(T_ref, makePerturbation(3.0, 0.10, seed));
  const calib::PipelineRun run = calib::runPipeline({c}, T0, o);
  const calib::CalibrationResult& r = run.result;
  // Spinning-LiDAR path: rings (from the field, or estimated) and edges of both kinds.
  EXPECT_GT(r.per_type[1].edge_points, 500u) << name;
  EXPECT_GT(r.per_type[2].edge_points, 100u) << name;
  if (r.converged) {
    const PoseError e = poseError(r.T_camera_lidar, T_ref);
    EXPECT_LT(e.rotation_deg, 0.5) << name << " claimed convergence: " << r.reason;
    EXPECT_LT(e.translation_cm, 10.0) << name << " claimed convergence: " << r.reason;
  } else {
    EXPECT_NE(r.failure, calib::FailureReason::kNone);
    EXPECT_FALSE(r.reason.empty());
  }
}

}  // namespace

TEST(RealCaptures, RoadBFromAPerturbedStartIsHonest) { expectHonest("road-b", 1); }

TEST(RealCaptures, RoadAFromAPerturbedStartIsHonest) { expectHonest("road-a", 1); }

TEST(RealCaptures, RoadBShowsWhatOneSweepDoesNotDetermine) {
  // Started at the reference, road-b's fine-stage runs (starts and probes) end at poses that match
  // about as many edge points over some 8 cm along the camera's y (down) axis, coupled with pitch,
  // where the Hessian claims about 0.9 cm (23 cm and 1.3 cm before the edges across rings). The result must say so (equally_good_runs), not only
  // give the Hessian's 1-sigma.
  const fs::path dir = fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/road-b";
  const fs::path data = fs::path(MFCALIB_SHARED_DIR) / "data/real";
  if (!fs::exists(data)) GTEST_SKIP() << "shared real captures not found in " << data;
  calib::PipelineOptions o;
  calib::applyCalibratorConfigFile(fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/config.yaml", &o.calibrator);
  const Capture c = loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(o));
  ASSERT_TRUE(c.ground_truth.has_value());
  const calib::CalibrationResult r = calib::runPipeline({c}, c.ground_truth->T_camera_lidar, o).result;
  ASSERT_GT(r.equally_good_runs, 0) << r.reason;
  int widest = 0;
  r.equally_good_translation_cm.maxCoeff(&widest);
  EXPECT_EQ(widest, 1) << "spread " << r.equally_good_translation_cm.transpose() << " cm";
  EXPECT_GT(r.equally_good_translation_cm.y(), 5.0);
  EXPECT_GT(r.equally_good_translation_cm.y(), 3.0 * r.sigma_translation_cm.y());
}
