// The calibrator on the shared real captures (docs/real-data.md): single sweeps of 64-ring spinning
// LiDARs, with the owners' reference extrinsics, all with the one configuration
// scenes/real/config.yaml; the verdict profile is chosen from each capture (one sweep: single_sweep).
// What is asserted is honesty: from a perturbed start the calibrator either says "not converged"
// with a reason, or converges within the bound of 0.5 deg / 10 cm of the reference; it
// never returns its start as a result. road-b must converge within that bound. Skipped when
// ../shared is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/metrics.hpp"

using namespace mfcalib;
namespace fs = std::filesystem;

namespace {

// The run's pose (the result, or the last pose of a refused run) against the reference.
PoseError expectHonest(const std::string& name, std::uint64_t seed, bool* converged = nullptr) {
  const fs::path dir = fs::path(MFCALIB_SOURCE_DIR) / "scenes/real" / name;
  calib::PipelineOptions o;
  calib::applyConfigFile(fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/config.yaml", &o);
  const Capture c = loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(o));
  EXPECT_TRUE(c.ground_truth.has_value()) << "the manifest names the reference as ground_truth";
  if (!c.ground_truth) return {};
  const Isometry3d T_ref = c.ground_truth->T_camera_lidar;
  const Isometry3d T0 = applyPerturbation(T_ref, makePerturbation(3.0, 0.10, seed));
  const calib::PipelineRun run = calib::runPipeline({c}, T0, o);
  const calib::CalibrationResult& r = run.result;
  EXPECT_EQ(r.verdict_profile, "single_sweep") << name << ": " << r.verdict_profile_reason;
  EXPECT_TRUE(r.verdict_profile_automatic);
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
  if (converged) *converged = r.converged;
  return poseError(r.T_camera_lidar, T_ref);
}

bool sharedDataPresent() { return fs::exists(fs::path(MFCALIB_SHARED_DIR) / "data/real"); }

}  // namespace

// Seed 1 is the start that ended 1.17 deg / 13.9 cm off before the paint edges across rings
// (docs/real-data.md); with the single-sweep profile chosen from the capture, seeds 1-10 all say
// "converged" within 0.25 deg / 6.5 cm.
TEST(RealCaptures, RoadBFromAPerturbedStartConvergesWithinTheBound) {
  if (!sharedDataPresent()) GTEST_SKIP() << "shared real captures not found in " << MFCALIB_SHARED_DIR << "/data/real";
  bool converged = false;
  const PoseError e = expectHonest("road-b", 1, &converged);
  EXPECT_TRUE(converged);
  EXPECT_LT(e.rotation_deg, 0.5);
  EXPECT_LT(e.translation_cm, 10.0);
}

// The premise of the dropout placement (ring_edges.cpp, depthCandidates): a real sweep often has no
// return from the firing next to the foreground. Measured: 360 of road-b's 3,950 depth candidates
// (9 %).
TEST(RealCaptures, RoadBHasDepthJumpsAcrossDropouts) {
  if (!sharedDataPresent()) GTEST_SKIP() << "shared real captures not found in " << MFCALIB_SHARED_DIR << "/data/real";
  calib::PipelineOptions o;
  const Capture c = loadCapture(readCaptureManifest(fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/road-b"),
                                calib::pipelineLoadOptions(o));
  const calib::SphericalEdgeStats s = calib::extractLidarEdges(c.cloud, o.lidar_edges).spherical;
  std::cout << "road-b: " << s.depth_dropouts << " of " << s.depth_pixels << " depth candidates across a dropout\n";
  EXPECT_GT(s.depth_dropouts, s.depth_pixels / 20);
}

TEST(RealCaptures, RoadAFromAPerturbedStartIsHonest) {
  if (!sharedDataPresent()) GTEST_SKIP() << "shared real captures not found in " << MFCALIB_SHARED_DIR << "/data/real";
  expectHonest("road-a", 1);
}

// The KITTI frame: an HDL-64E .bin without a ring field, whose rings come from the firing order
// (core/firing_order.hpp), and KITTI's calib.txt as intrinsics and reference extrinsic.
TEST(RealCaptures, KittiFromAPerturbedStartIsHonest) {
  if (!sharedDataPresent()) GTEST_SKIP() << "shared real captures not found in " << MFCALIB_SHARED_DIR << "/data/real";
  calib::PipelineOptions o;
  const Capture c = loadCapture(readCaptureManifest(fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/kitti"),
                                calib::pipelineLoadOptions(o));
  ASSERT_NE(c.cloud.field("ring"), nullptr) << "no ring field derived from the firing order";
  expectHonest("kitti", 1);
}

TEST(RealCaptures, RoadBShowsWhatOneSweepDoesNotDetermine) {
  // Started at the reference, road-b's fine-stage runs with the probe on (starts, probes,
  // global-step restarts) end at poses that match about as many edge points up to 0.21 deg and
  // 6.9 cm (along y) away, where the Hessian claims 0.3-0.6 cm and 0.02 deg (before the edges
  // across rings, 23 cm along y). The result must say so (equally_good_runs), not only give the
  // Hessian's 1-sigma. The probe is off by default (it paid nowhere on the populations,
  // docs/validation.md); without it the starts and restarts end within 0.6 cm of each other.
  const fs::path dir = fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/road-b";
  const fs::path data = fs::path(MFCALIB_SHARED_DIR) / "data/real";
  if (!fs::exists(data)) GTEST_SKIP() << "shared real captures not found in " << data;
  calib::PipelineOptions o;
  calib::applyConfigFile(fs::path(MFCALIB_SOURCE_DIR) / "scenes/real/config.yaml", &o);
  o.calibrator.probe.translation_cm = 25.0;
  o.calibrator.probe.rotation_deg = 2.0;
  const Capture c = loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(o));
  ASSERT_TRUE(c.ground_truth.has_value());
  const calib::CalibrationResult r = calib::runPipeline({c}, c.ground_truth->T_camera_lidar, o).result;
  ASSERT_GT(r.equally_good_runs, 0) << r.reason;
  int widest = 0;
  const double spread = r.equally_good_translation_cm.maxCoeff(&widest);
  EXPECT_GT(spread, 3.0) << "spread " << r.equally_good_translation_cm.transpose() << " cm";
  EXPECT_GT(spread, 3.0 * r.sigma_translation_cm[widest]) << "spread " << r.equally_good_translation_cm.transpose() << " cm";
  EXPECT_GT(r.equally_good_rotation_deg, 3.0 * r.sigma_rotation_deg.maxCoeff())
      << "rotation spread " << r.equally_good_rotation_deg << " deg, 1-sigma " << r.sigma_rotation_deg.transpose();
}
