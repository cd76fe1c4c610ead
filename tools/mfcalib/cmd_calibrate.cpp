// mfcalib calibrate: CAPTURE... -> extrinsic. Thin: flags -> PipelineOptions -> runPipeline() -> files.
// Exit codes: 0 converged, 3 ran but not converged (result.json says why; no extrinsic is written),
// 1 bad input, 2 bad command line.
#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "command.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/metrics.hpp"

#ifdef MFCALIB_HAVE_CALIB
#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/calib/io/overlay.hpp"
#include "mfcalib/calib/io/progress_text.hpp"
#include "mfcalib/calib/io/result_json.hpp"
#include "mfcalib/calib/pipeline.hpp"

namespace {

// Beyond these a perturbation is not a start near the answer but a random pose (or meaningless).
constexpr double kMaxPerturbationDeg = 180.0;
constexpr double kMaxPerturbationCm = 10000.0;

void checkPerturbation(const char* flag, double v, double max) {
  if (!std::isfinite(v) || v < 0.0 || v > max) {
    std::ostringstream s;
    s << flag << " must be a finite number in [0, " << max << "] (got " << v << ")";
    throw mfcalib::Error(s.str(), mfcalib::ExitCode::kUsage);
  }
}

struct CalibrateFlags {
  std::vector<std::string> captures;
  std::string output, initial, config, edges;
  bool no_beam = false, no_pictures = false, no_coarse = false;
  double perturb_deg = 0.0, perturb_cm = 0.0;
  std::uint64_t seed = 0;
};

std::string poseLine(const mfcalib::Isometry3d& T) {
  std::ostringstream s;
  const Eigen::Quaterniond q(T.linear());
  s << std::fixed << std::setprecision(5) << "t = [" << T.translation().x() << ", " << T.translation().y() << ", "
    << T.translation().z() << "] m, q (w x y z) = [" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << "]";
  return s.str();
}

using Say = std::function<void(const std::string&)>;

/// The calibrator's options from --config and the flags, all checked before any file is read
/// (exit 2): a NaN or infinite perturbation, an unknown edge type, an output folder that must not be
/// replaced.
mfcalib::calib::PipelineOptions optionsFromFlags(const CalibrateFlags& f) {
  using namespace mfcalib;
  cli::rethrowAsUsage([&] {
    checkPerturbation("--perturb-deg", f.perturb_deg, kMaxPerturbationDeg);
    checkPerturbation("--perturb-cm", f.perturb_cm, kMaxPerturbationCm);
    checkFolderReplaceable(f.output, "result.json");
  });
  calib::PipelineOptions options;
  if (!f.config.empty()) {
    // A value of the wrong JSON type escapes the config reader as nlohmann's exception: name the file.
    withFileErrors(f.config, [&] { calib::applyConfigFile(f.config, &options); });
  }
  cli::rethrowAsUsage([&] {
    if (f.no_beam) options.calibrator.beam.enabled = false;
    if (f.no_coarse) options.calibrator.coarse.enabled = false;
    if (!f.edges.empty()) options.calibrator.use_types = calib::parseEdgeTypeList(f.edges);
    options.check();
  });
  return options;
}

/// The start: --initial, else the capture's guess; a perturbation applies to it (or to the ground truth).
mfcalib::Isometry3d startPose(const CalibrateFlags& f, const mfcalib::Capture& first, const Say& say) {
  using namespace mfcalib;
  std::optional<Isometry3d> base;
  std::string base_name;
  if (!f.initial.empty()) {
    base = readExtrinsicFile(f.initial).T_camera_lidar;
    base_name = f.initial;
  } else if (first.initial) {
    base = first.initial->T_camera_lidar;
    base_name = "the capture's initial extrinsic";
  }
  const bool perturb = f.perturb_deg > 0.0 || f.perturb_cm > 0.0;  // finite and >= 0 (checked before)
  if (!base && perturb && first.ground_truth) {
    base = first.ground_truth->T_camera_lidar;
    base_name = "the ground truth";
  }
  if (!base)
    throw Error("no initial extrinsic: give --initial FILE, add initial_extrinsic to capture.yaml, or use --perturb-deg/--perturb-cm on a capture with ground truth",
                ExitCode::kUsage);
  if (!perturb) {
    say("start: " + base_name);
    return *base;
  }
  std::ostringstream s;
  s << "start: " << base_name << " perturbed by " << f.perturb_deg << " deg / " << f.perturb_cm << " cm (seed " << f.seed << ")";
  say(s.str());
  return applyPerturbation(*base, makePerturbation(f.perturb_deg, f.perturb_cm / 100.0, f.seed));
}

/// The result files (result.json, and the extrinsic files when converged), written as a whole
/// folder (core/atomic_file.hpp): killed at any moment, `-o` holds the previous output or this
/// result, never this result.json beside the last run's extrinsic or pictures. Returns the paths
/// as named by `out`; `*final_dir` is the folder with symbolic links resolved.
mfcalib::calib::WrittenOutputs writeResult(const std::filesystem::path& out, const mfcalib::calib::CalibrationResult& r,
                                           std::filesystem::path* final_dir) {
  mfcalib::calib::WrittenOutputs written;
  *final_dir = mfcalib::writeFolderAtomic(out, "result.json", [&](const std::filesystem::path& tmp) {
    written = mfcalib::calib::writeCalibrationOutputs(tmp, r);
  });
  written.result_json = out / written.result_json.filename();
  if (written.extrinsic) written.extrinsic = out / written.extrinsic->filename();
  if (written.exports) written.exports = out / written.exports->filename();
  return written;
}

/// The pictures, after the result: a second whole-folder write holds copies of the result files
/// and the pictures, and takes the place of the result-only folder in one step. So `-o` passes from
/// the previous output to this result without pictures (what --no-pictures writes) to this result
/// with all its pictures, and a run killed while drawing leaves the middle state, never a part of
/// the pictures or another run's.
void addPictures(const std::filesystem::path& result_dir, const mfcalib::calib::PipelineRun& run,
                 const std::vector<mfcalib::Capture>& captures, const mfcalib::Isometry3d& T0) {
  namespace fs = std::filesystem;
  mfcalib::writeFolderAtomic(result_dir, "result.json", [&](const fs::path& tmp) {
    for (const fs::directory_entry& e : fs::directory_iterator(result_dir))
      if (e.is_regular_file()) fs::copy_file(e.path(), tmp / e.path().filename());
    for (std::size_t i = 0; i < run.views.size(); ++i) {
      const std::string prefix = run.views.size() > 1 ? "capture" + std::to_string(i) + "_" : "";
      mfcalib::calib::writePictures(tmp, prefix, run.images[i], run.views[i], run.diagnostics[i], &captures[i].cloud, T0,
                                    run.result.T_camera_lidar);
    }
  });
}

/// The verdict, the pose and its uncertainty, as the user reads them.
std::string verdictText(const mfcalib::calib::CalibrationResult& r) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3);
  if (r.converged) {
    s << "converged: " << r.reason << "\n";
    s << "T_camera_lidar: " << poseLine(r.T_camera_lidar) << "\n";
    s << "1-sigma: rotation " << r.reported_sigma_rotation_deg.transpose() << " deg, translation "
      << r.reported_sigma_translation_cm.transpose() << " cm (camera x right, y down, z forward), of which the Hessian "
      << r.sigma_rotation_deg.transpose() << " deg, " << r.sigma_translation_cm.transpose() << " cm; region jackknife "
      << r.jackknife_sigma_rotation_deg.transpose() << " deg, " << r.jackknife_sigma_translation_cm.transpose()
      << " cm; systematic edge shifts " << r.edge_bias_sigma_rotation_deg.transpose() << " deg, "
      << r.edge_bias_sigma_translation_cm.transpose() << " cm\n";
    for (const auto& w : r.weakly_determined) {
      static const char* axes[3] = {"x, right", "y, down", "z, forward"};
      int main_axis = 0;
      w.translation_direction.cwiseAbs().maxCoeff(&main_axis);
      s << "WEAKLY DETERMINED: translation along camera (" << w.translation_direction.transpose() << ") [mostly "
        << axes[main_axis] << "]: 1-sigma " << w.sigma_translation_cm << " cm (with " << w.sigma_rotation_deg
        << " deg of rotation); the other directions meet the bounds\n";
    }
  } else {
    s << "NOT CONVERGED (" << mfcalib::calib::failureReasonName(r.failure) << "): " << r.reason << "\n";
    // What the data determined at the last pose (not a result): shows which directions are weak.
    if (r.sigma_translation_cm.squaredNorm() > 0.0)
      s << "1-sigma at the last pose: rotation " << r.sigma_rotation_deg.transpose() << " deg, translation "
        << r.sigma_translation_cm.transpose() << " cm (camera x right, y down, z forward; Hessian)\n";
  }
  // Other runs that fit about as well (CalibrationResult::equally_good_runs), when they lie farther
  // than 3 of the Hessian's 1-sigma on some axis: the Hessian understates the uncertainty there.
  const bool wider = r.equally_good_rotation_deg > 3.0 * r.sigma_rotation_deg.maxCoeff() ||
                     (r.equally_good_translation_cm.array() > 3.0 * r.sigma_translation_cm.array()).any();
  if (r.equally_good_runs > 0 && wider)
    s << r.equally_good_runs << " other fine-stage run(s) fit about as well, up to " << r.equally_good_rotation_deg
      << " deg / " << r.equally_good_translation_cm.transpose()
      << " cm (camera x, y, z) away: the capture does not determine the pose better than that, whatever the "
         "1-sigma says\n";
  if (r.error_final) {
    s << "vs ground truth: start " << r.error_initial->rotation_deg << " deg / " << r.error_initial->translation_cm
      << " cm, " << (r.converged ? "result " : "last pose ") << r.error_final->rotation_deg << " deg / "
      << r.error_final->translation_cm << " cm\n";
  }
  return s.str();
}

std::string writtenText(const mfcalib::calib::WrittenOutputs& written, double seconds) {
  std::ostringstream s;
  s << "wrote " << written.result_json.string();
  if (written.extrinsic) s << ", " << written.extrinsic->string() << ", " << written.exports->string();
  else s << " (no extrinsic file: the run did not converge)";
  s << " in " << std::fixed << std::setprecision(2) << seconds << " s\n";
  return s.str();
}

int runCalibrate(const CalibrateFlags& f, const mfcalib::cli::CommonFlags& common) {
  using namespace mfcalib;
  const bool quiet = common.quiet;
  const Say say = [&](const std::string& s) { if (!quiet) std::cout << "  " << s << "\n" << std::flush; };
  const calib::PipelineOptions options = optionsFromFlags(f);

  std::vector<Capture> captures;
  for (const auto& dir : f.captures) {
    if (!quiet) std::cout << "loading " << dir << "\n" << std::flush;
    captures.push_back(loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(options)));
    const Capture& c = captures.back();
    say(std::to_string(c.cloud.size()) + " points, image " + std::to_string(c.image_width) + "x" +
        std::to_string(c.image_height) + ", LiDAR model " + (c.manifest.lidar_model.empty() ? "unknown" : c.manifest.lidar_model));
    for (const auto& w : c.warnings) std::cerr << "mfcalib: warning: " << dir << ": " << w << "\n";
  }
  const Isometry3d T0 = startPose(f, captures.front(), say);

  if (!quiet) std::cout << "calibrating\n" << std::flush;
  const calib::PipelineRun run = calib::runPipeline(captures, T0, options, calib::progressLines(say));
  const calib::CalibrationResult& r = run.result;
  for (const auto& w : r.warnings) std::cerr << "mfcalib: warning: " << w << "\n";
  // The result is written and reported before the pictures are drawn (addPictures).
  std::filesystem::path result_dir;
  const calib::WrittenOutputs written = writeResult(f.output, r, &result_dir);
  (r.converged ? std::cout : std::cerr) << verdictText(r) << writtenText(written, r.total_seconds) << std::flush;
  if (!f.no_pictures) {
    const auto t = std::chrono::steady_clock::now();
    addPictures(result_dir, run, captures, T0);
    std::ostringstream s;
    s << "pictures written in " << std::fixed << std::setprecision(2)
      << std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count() << " s";
    say(s.str());
  }
  return static_cast<int>(r.converged ? ExitCode::kOk : ExitCode::kNotConverged);
}

mfcalib::cli::RunFn setupCalibrate(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<CalibrateFlags>();
  sub.add_option("captures", f->captures, "Capture folders of one rig (calibrated jointly into one extrinsic)")->required();
  sub.add_option("-o,--output", f->output, "Output folder: result.json, extrinsic.yaml (only when converged), pictures")->required();
  sub.add_option("--initial", f->initial, "Initial extrinsic T_camera_lidar (default: the capture's initial_extrinsic)");
  sub.add_option("--config", f->config, "YAML file of calibrator options (see docs/calibrator.md)");
  sub.add_flag("--no-beam-correction", f->no_beam, "Do not correct the beam-divergence inflation of depth edges");
  sub.add_flag("--no-coarse", f->no_coarse, "Skip the coarse stage (start the fine stage at the initial guess)");
  sub.add_option("--edges", f->edges, "Edge types to use: comma list of dc, dd, int (default all)");
  sub.add_option("--perturb-deg", f->perturb_deg, "Perturb the start by exactly this rotation (degrees, random axis)");
  sub.add_option("--perturb-cm", f->perturb_cm, "Perturb the start by exactly this translation (cm, random direction)");
  sub.add_option("--seed", f->seed, "Seed of the perturbation");
  sub.add_flag("--no-pictures", f->no_pictures, "Do not write the overlay pictures and the coloured cloud");
  const mfcalib::cli::CommonFlags* flags = &common;
  return [f, flags]() { return runCalibrate(*f, *flags); };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("calibrate", "Calibrate T_camera_lidar from one or more captures (MFCalib)", 40, setupCalibrate);
#endif
