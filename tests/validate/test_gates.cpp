// CI accuracy gates on small simulated captures (short integration, reduced camera resolution), so
// they run in well under a minute. Bounds come from measured values with a stated margin: they fail
// when accuracy regresses, and the degenerate scene must be reported as not converged.
//
// Measured on 2026-12-16 at c733d41 (4 s Avia, 16 sub-rays, 640x512 camera at 4 spp, 3 starts at
// 5 deg / 10 cm, `mfcalib validate office lab --trials 3 --time 4 --sub-rays 16 --width 640 --height 512
// --spp 4`): office converges every time to 0.155 deg / 1.38 cm, lab to 0.048 deg / 0.55 cm (before
// the pole filter, settling rules and probe step: 0.188 / 1.69 and 0.064 / 0.54). Measured again at
// 98a3310 (after the depth-edge boundary rule): office 0.155 / 1.37, lab 0.042 / 0.50. Measured again
// at 1267cc0, on the simulator's clipped, edge-refined beam (new captures): office 0.134 / 1.25, lab
// 0.036 / 0.38. The gates demand convergence and bound the errors at the measured values x 1.5. (Half-resolution images and 4 s
// of scan are far from the 30 s / 1280x1024 captures of docs/validation.md, hence larger errors.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/metrics.hpp"
#include "validate/plan.hpp"
#include "validate/runner.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;

namespace {

RunnerOptions gateOptions() {
  RunnerOptions o;
  o.scenes_dir = std::filesystem::path(MFCALIB_SOURCE_DIR) / "scenes";
  // A folder of this process: a capture cached by an older build must never be judged by a newer one.
  o.cache_dir = std::filesystem::temp_directory_path() / ("mfcalib_gate_" + std::to_string(::getpid()));
  o.sim.sub_rays = 16;
  o.sim.camera_width = 640;
  o.sim.camera_height = 512;
  o.sim.samples_per_pixel = 4;
  return o;
}

std::vector<TrialRecord> run(const std::string& scene, int trials, const std::vector<std::string>& configs,
                              double integration_s = 2.0, const std::filesystem::path& trial_log_dir = {}) {
  ValidationPlan plan;
  plan.scenes = {scene};
  plan.trials = trials;
  plan.integration_s = integration_s;
  plan.configs = configs;
  RunnerOptions o = gateOptions();
  o.trial_log_dir = trial_log_dir;
  return runTrials(expandPlan(plan), plan, o);
}

void expectConverged(const std::string& scene, double max_rotation_deg, double max_translation_cm) {
  for (const auto& r : run(scene, 3, {"all"}, 4.0)) {
    ASSERT_TRUE(r.ran) << r.reason;
    EXPECT_NEAR(r.initial_rotation_deg, 5.0, 1e-9);
    EXPECT_NEAR(r.initial_translation_cm, 10.0, 1e-9);
    EXPECT_TRUE(r.calibrator_converged) << scene << ": " << r.reason;
    EXPECT_EQ(r.verdict_profile, "accumulated");
    EXPECT_LT(r.rotation_deg, max_rotation_deg) << scene << ": " << r.reason;
    EXPECT_LT(r.translation_cm, max_translation_cm) << scene << ": " << r.reason;
  }
}

}  // namespace

TEST(Gates, OfficeConvergesFromFiveDegreesTenCentimetres) { expectConverged("office", 0.20, 1.87); }

TEST(Gates, LabConvergesFromFiveDegreesTenCentimetres) { expectConverged("lab", 0.054, 0.57); }

TEST(Gates, DegenerateSceneIsReportedAsNotConverged) {
  // With trial logs: each trial's calibrator narration ends in the verdict the record carries.
  const std::filesystem::path logs = gateOptions().cache_dir / "logs";
  for (const auto& r : run("degenerate", 2, {"all"}, 2.0, logs)) {
    ASSERT_TRUE(r.ran) << r.reason;
    EXPECT_FALSE(r.calibrator_converged) << "the degenerate scene must not be reported as calibrated";
    EXPECT_FALSE(r.reason.empty());
    const std::filesystem::path log = logs / r.spec.logFileName();
    EXPECT_EQ(r.spec.logFileName(), "degenerate_avia_2s_all_5deg_10cm_t" + std::to_string(r.spec.trial) + "_s" +
                                        std::to_string(r.spec.seed) + ".log");
    ASSERT_TRUE(std::filesystem::exists(log)) << log;
    const std::string text = readText(log);
    EXPECT_EQ(text.rfind("edge points used: ", 0), 0u) << text;
    EXPECT_NE(text.find("result: not converged: " + r.reason), std::string::npos) << text;
  }
}

// The beam correction must keep helping where inflation does not cancel: on the beam scene (bright
// boards whose only depth jumps are upper edges, inflated across the wide axis). Measured on
// 2026-12-16 at c733d41 (10 s Avia, 16 sub-rays, 640x512 at 4 spp, 3 starts; `mfcalib validate beam
// --configs all all-nobeam --trials 3 --time 10 --sub-rays 16 --width 640 --height 512 --spp 4`): with
// the correction every start converges to 0.065 deg / 0.78 cm; without it they end at 0.401 deg /
// 3.95 cm, accepted by the calibrator but over the table's 3 cm (ratios 0.16 and 0.20; before this
// day's calibrator changes 0.120 / 1.28 with the correction). At 98a3310, after the depth-edge
// boundary rule: 0.025 / 0.46 with the correction, 0.351 / 3.48 without (ratios 0.07 and 0.13). At
// 1267cc0, on the new captures (clipped, edge-refined beam): 0.028 / 0.705 with, 0.370 / 3.72 without
// (ratios 0.08 and 0.19).
// Gates: the correction must at least halve both errors
// (the target) and keep converging within measured x 1.5.
TEST(Gates, BeamCorrectionHalvesTheErrorOnTheBeamScene) {
  double rot[2] = {0, 0}, trans[2] = {0, 0};
  int n[2] = {0, 0};
  for (const auto& r : run("beam", 3, {"all", "all-nobeam"}, 10.0)) {
    ASSERT_TRUE(r.ran) << r.reason;
    const int k = r.spec.config == "all" ? 0 : 1;
    rot[k] += r.rotation_deg;
    trans[k] += r.translation_cm;
    ++n[k];
    if (k == 0) {
      EXPECT_TRUE(r.calibrator_converged) << r.reason;
      EXPECT_LT(r.rotation_deg, 0.042) << r.reason;
      EXPECT_LT(r.translation_cm, 1.06) << r.reason;
    }
  }
  ASSERT_EQ(n[0], 3);
  ASSERT_EQ(n[1], 3);
  EXPECT_LT(rot[0], 0.5 * rot[1]) << "rotation error with / without the beam correction: " << rot[0] / 3 << " / "
                                  << rot[1] / 3 << " deg";
  EXPECT_LT(trans[0], 0.5 * trans[1]) << "translation error with / without: " << trans[0] / 3 << " / " << trans[1] / 3
                                      << " cm";
}

// A validate trial is replayed exactly by `mfcalib calibrate CAPTURE --edges TYPES --perturb-deg D
// --perturb-cm C --seed SEED` (the pipeline the command runs): both extract every edge type and then
// select, so an ablation row of trials.csv can be rerun and inspected by hand.
TEST(Gates, AnAblationTrialReplaysThroughTheCalibratePipeline) {
  ValidationPlan plan;
  plan.scenes = {"office"};
  plan.trials = 1;
  plan.integration_s = 4.0;
  plan.configs = {"int"};
  const RunnerOptions o = gateOptions();
  const std::vector<TrialRecord> records = runTrials(expandPlan(plan), plan, o);
  ASSERT_EQ(records.size(), 1u);
  ASSERT_TRUE(records[0].ran) << records[0].reason;
  const std::filesystem::path dir = ensureCapture("office", "avia", 4.0, o);
  calib::PipelineOptions po;
  po.calibrator.use_types = {false, false, true};
  const Capture c = loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(po));
  ASSERT_TRUE(c.ground_truth);
  const Isometry3d& T_gt = c.ground_truth->T_camera_lidar;
  const Isometry3d T0 = applyPerturbation(T_gt, makePerturbation(plan.perturb_deg, plan.perturb_cm / 100.0, records[0].spec.seed));
  const calib::CalibrationResult res = calib::runPipeline({c}, T0, po).result;
  EXPECT_EQ(res.converged, records[0].calibrator_converged) << res.reason;
  EXPECT_EQ(res.reason, records[0].reason);
  EXPECT_DOUBLE_EQ(rotationErrorDeg(res.T_camera_lidar, T_gt), records[0].rotation_deg);
  EXPECT_DOUBLE_EQ(translationErrorCm(res.T_camera_lidar, T_gt), records[0].translation_cm);
}
