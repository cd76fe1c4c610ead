// CI gate for spinning LiDARs: simulated single 0.1 s sweeps of a 64-ring sensor (spin64, no ring
// field: rings estimated from elevation bands) in four street arrangements with the same rig,
// calibrated jointly from 3 deg / 10 cm. One sweep does not determine the translation to the 1 cm
// bound, and the verdict held to it says so; alone it gets the single-sweep profile and, when it
// converges, lands within 0.5 deg / 10 cm. Four sweeps together meet the default bounds (three:
// 1.02x the bound).
//
// Measured on 2026-12-16 with the simulator's defaults (32 sub-rays, 1280x1024 at 16 spp), streets
// seeds 1-4, starts seeds 1-5: joint 0.04-0.06 deg / 1.6-2.0 cm, converged; each single sweep
// `unconstrained` (scripts/spin-sweeps.sh gives the full table, docs/real-data.md). Bounds: measured x 1.5.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/sim/scene_generator.hpp"
#include "validate/runner.hpp"

using namespace mfcalib;
namespace fs = std::filesystem;

namespace {

struct Sweeps {
  std::vector<Capture> captures;
  Isometry3d T_true = Isometry3d::Identity();
  fs::path dir;  ///< removed with the test's data (the pipeline reads the images from it)
  Sweeps() = default;
  Sweeps(Sweeps&&) = default;
  ~Sweeps() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

Sweeps simulateSweeps(int count) {
  validate::RunnerOptions o;
  o.cache_dir = fs::temp_directory_path() / ("mfcalib_gate_spin_" + std::to_string(::getpid()));
  // The simulator's defaults (32 sub-rays, 16 spp): at 16 sub-rays / 4 spp the joint run limit-cycles
  // just above the convergence threshold (0.0023 deg / 0.024 cm per round after 30 rounds).
  fs::create_directories(o.cache_dir);
  Sweeps s;
  const calib::PipelineOptions po;
  for (int seed = 1; seed <= count; ++seed) {
    sim::SceneGeneratorOptions g;
    g.kind = "street";
    g.seed = static_cast<std::uint64_t>(seed);
    const fs::path glb = o.cache_dir / ("street" + std::to_string(seed) + ".glb");
    sim::writeSceneGlb(sim::generateScene(g), glb);
    const fs::path dir = validate::ensureCapture(glb.string(), "spin64", 0.1, o);
    s.captures.push_back(loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(po)));
    EXPECT_TRUE(s.captures.back().ground_truth.has_value());
  }
  s.T_true = s.captures.front().ground_truth->T_camera_lidar;
  s.dir = o.cache_dir;
  return s;
}

}  // namespace

TEST(GateSpinning, FourSweepsCalibrateJointlyWhereOneIsHeldToTheSingleSweepProfile) {
  const Sweeps s = simulateSweeps(4);
  for (const auto& c : s.captures)  // the same rig in every arrangement
    EXPECT_LT(poseError(c.ground_truth->T_camera_lidar, s.T_true).translation_cm, 1e-6);
  const Isometry3d T0 = applyPerturbation(s.T_true, makePerturbation(3.0, 0.10, 1));
  const calib::PipelineOptions po;

  // One sweep alone gets the single-sweep profile (search/sweep_profile.hpp); held to the default
  // bounds it must not claim a 1 cm translation.
  const calib::PipelineRun one = calib::runPipeline({s.captures.front()}, T0, po);
  EXPECT_EQ(one.result.verdict_profile, "single_sweep") << one.result.verdict_profile_reason;
  EXPECT_TRUE(one.result.verdict_profile_automatic);
  if (one.result.converged) {
    const PoseError e1 = poseError(one.result.T_camera_lidar, s.T_true);
    EXPECT_LT(e1.rotation_deg, 0.5) << one.result.reason;
    EXPECT_LT(e1.translation_cm, 10.0) << one.result.reason;
  }
  calib::PipelineOptions strict = po;
  strict.verdict_profile.choice = calib::VerdictProfile::kAccumulated;
  const calib::PipelineRun one_strict = calib::runPipeline({s.captures.front()}, T0, strict);
  EXPECT_EQ(one_strict.result.verdict_profile, "accumulated");
  EXPECT_FALSE(one_strict.result.converged) << "a single sweep claimed a 1 cm translation: " << one_strict.result.reason;
  EXPECT_FALSE(one_strict.result.reason.empty());

  const calib::PipelineRun joint = calib::runPipeline(s.captures, T0, po);
  EXPECT_EQ(joint.result.verdict_profile, "accumulated") << joint.result.verdict_profile_reason;
  ASSERT_TRUE(joint.result.converged) << joint.result.reason;
  const PoseError e = poseError(joint.result.T_camera_lidar, s.T_true);
  EXPECT_LT(e.rotation_deg, 0.10);
  EXPECT_LT(e.translation_cm, 3.0);
  // Four sweeps determine the translation better than one (Hessian 1-sigma, every axis).
  for (int a = 0; a < 3; ++a) EXPECT_LT(joint.result.sigma_translation_cm[a], one_strict.result.sigma_translation_cm[a]);

  // With the weak tier on, a single sweep may converge, but only by naming its weak translation
  // directions with their 1-sigma (between the 1 cm bound and the 10 cm weak bound).
  calib::PipelineOptions weak = po;
  weak.calibrator.verdict.weak_sigma_translation_cm = 10.0;
  int with_weak = 0;
  for (const auto& c : s.captures) {
    const calib::PipelineRun r = calib::runPipeline({c}, T0, weak);
    if (!r.result.converged) continue;
    if (r.result.weakly_determined.empty()) {
      EXPECT_LE(r.result.worst_direction_ratio, 1.0) << r.result.reason;
      continue;
    }
    ++with_weak;
    EXPECT_NE(r.result.reason.find("weakly determined"), std::string::npos) << r.result.reason;
    for (const auto& w : r.result.weakly_determined) {
      EXPECT_GT(w.sigma_translation_cm, 0.5);
      EXPECT_LE(w.sigma_translation_cm, 10.0);
      EXPECT_LE(w.sigma_rotation_deg, weak.calibrator.verdict.max_sigma_rotation_deg + 1e-9);
      EXPECT_NEAR(w.translation_direction.norm(), 1.0, 1e-9);
    }
  }
  EXPECT_GE(with_weak, 1) << "no single sweep converged with a weak direction";
}
