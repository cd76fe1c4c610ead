// mfcalib demo: the main job on an embedded default. Simulates a bundled scene (Avia + 1280x1024
// camera), calibrates it from the ground truth perturbed by exactly 5 deg / 10 cm, prints the error
// against the ground truth and writes the result and overlays. Thin: the work is in sim, calib, validate.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "scenes_dir.hpp"

#if defined(MFCALIB_HAVE_SIM) && defined(MFCALIB_HAVE_CALIB)
#include "mfcalib/calib/io/overlay.hpp"
#include "mfcalib/calib/io/progress_text.hpp"
#include "mfcalib/calib/io/result_json.hpp"
#include "mfcalib/core/metrics.hpp"
#include "validate/runner.hpp"

namespace {

struct DemoFlags {
  std::string output = "out/demo";
  std::string scene = "office";
  std::string scenes_dir;
  std::string lidar_model = "avia";
  double time_s = 10.0;
  double perturb_deg = 5.0, perturb_cm = 10.0;
  std::uint64_t seed = 7;
};

int runDemo(const DemoFlags& f, const mfcalib::cli::CommonFlags& common) {
  using namespace mfcalib;
  namespace fs = std::filesystem;
  auto say = [&](const std::string& s) { if (!common.quiet) std::cout << s << "\n" << std::flush; };

  cli::rethrowAsUsage([&] {
    for (const double v : {f.perturb_deg, f.perturb_cm, f.time_s})
      if (!std::isfinite(v) || v < 0.0) throw Error("--perturb-deg, --perturb-cm and --time must be finite and >= 0");
  });
  validate::RunnerOptions ro;
  ro.scenes_dir = cli::scenesDir(f.scenes_dir);
  ro.cache_dir = fs::path(f.output) / "captures";
  ro.progress = say;
  cli::rethrowAsUsage([&] { ro.check(); });
  const fs::path capture_dir = validate::ensureCapture(f.scene, f.lidar_model, f.time_s, ro);
  const Capture capture = loadCapture(readCaptureManifest(capture_dir), calib::pipelineLoadOptions(ro.pipeline));
  if (!capture.ground_truth) throw Error(capture_dir, "capture has no ground truth");
  const Isometry3d T_gt = capture.ground_truth->T_camera_lidar;
  const Isometry3d T0 = applyPerturbation(T_gt, makePerturbation(f.perturb_deg, f.perturb_cm / 100.0, f.seed));
  say("calibrating " + capture_dir.string() + " from a guess " + std::to_string(f.perturb_deg) + " deg / " +
      std::to_string(f.perturb_cm) + " cm off the ground truth");

  calib::PipelineRun run = calib::runPipeline({capture}, T0, ro.pipeline, calib::progressLines([&](const std::string& s) { say("  " + s); }));
  const fs::path out = fs::path(f.output) / "calibration";
  writeFolderAtomic(out, "result.json", [&](const fs::path& tmp) {
    (void)calib::writeCalibrationOutputs(tmp, run.result);
    if (!run.views.empty() && !run.images.empty() && !run.diagnostics.empty())
      calib::writePictures(tmp, "", run.images[0], run.views[0], run.diagnostics[0], &capture.cloud, T0,
                           run.result.converged ? run.result.T_camera_lidar : T0);
  });

  const PoseError e0 = poseError(T0, T_gt), e1 = poseError(run.result.T_camera_lidar, T_gt);
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "initial error: " << e0.rotation_deg << " deg / " << std::setprecision(2) << e0.translation_cm << " cm\n";
  if (!run.result.converged) {
    std::cout << "NOT converged: " << run.result.reason << "\n";
    return static_cast<int>(ExitCode::kNotConverged);
  }
  std::cout << std::setprecision(3) << "final error:   " << e1.rotation_deg << " deg / " << std::setprecision(2)
            << e1.translation_cm << " cm (reported 1-sigma per camera axis: " << std::setprecision(3)
            << run.result.reported_sigma_rotation_deg.transpose() << " deg, " << std::setprecision(2)
            << run.result.reported_sigma_translation_cm.transpose() << " cm)\n";
  std::cout << "result: " << (out / "result.json").string() << "; overlays in " << out.string() << "\n";
  return 0;
}

mfcalib::cli::RunFn setupDemo(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<DemoFlags>();
  sub.add_option("-o,--output", f->output, "Output folder (capture, result, overlays)")->capture_default_str();
  sub.add_option("--scene", f->scene, "Bundled scene name or a .glb file")->capture_default_str();
  sub.add_option("--scenes-dir", f->scenes_dir, "Folder of the bundled scenes");
  sub.add_option("--lidar-model", f->lidar_model, "LiDAR model")->capture_default_str();
  sub.add_option("--time", f->time_s, "Integration time, seconds")->capture_default_str();
  sub.add_option("--perturb-deg", f->perturb_deg, "Initial rotation error, degrees (exact)")->capture_default_str();
  sub.add_option("--perturb-cm", f->perturb_cm, "Initial translation error, centimetres (exact)")->capture_default_str();
  sub.add_option("--seed", f->seed, "Perturbation seed")->capture_default_str();
  const mfcalib::cli::CommonFlags* c = &common;
  return [f, c]() { return runDemo(*f, *c); };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("demo", "Simulate a bundled scene, calibrate from a perturbed guess, report the error", 5,
                         setupDemo);
#endif
