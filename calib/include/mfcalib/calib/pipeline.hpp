#pragma once
// The whole MFCalib pipeline on loaded capture folders: per capture, LiDAR edges (lidar_edges.hpp),
// image edges, the beam from the capture's LiDAR model; then the joint registration (calibrator.hpp)
// and the comparison with ground truth where the capture has it. The CLI and the validation suite
// call this; tests of the stages call them directly.
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/calib/calibrator.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/calib/search/sweep_profile.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/image_io.hpp"

namespace mfcalib::calib {

struct PipelineOptions {
  LidarEdgeOptions lidar_edges;
  ImageEdgeOptions image_edges;
  VerdictProfileOptions verdict_profile;
  CalibratorOptions calibrator;
  void check() const;
  /// The registration's keys sit at the top level of a configuration file, beside these two.
  template <class V>
  void visit(V& v) {
    v.group("lidar_edges", lidar_edges, "the three kinds of LiDAR edges (Sec. III-B)");
    v.group("image_edges", image_edges, "image edges: Canny with thresholds from the image's noise, sub-pixel positions");
    v.group("verdict_profile", verdict_profile, "the verdict's profile: one sweep of a spinning LiDAR, or the default bounds");
    calibrator.visit(v);
  }
};

/// Everything a run produced, for the result files and the pictures.
struct PipelineRun {
  CalibrationResult result;
  std::vector<CalibrationView> views;        ///< prepared captures (edges, camera, beam)
  std::vector<ViewDiagnostics> diagnostics;  ///< used points and final matches per capture
  std::vector<Image8> images;                ///< the camera images as loaded
};

/// How to load a capture for the pipeline: only the cloud fields it reads (intensity and the ring
/// field besides x y z). Loading a 30 s simulated capture with all its ground-truth fields costs
/// three times the memory and several seconds (docs/performance.md). The image's header only:
/// runPipeline decodes its pixels, and refuses damaged ones, before calibrating.
CaptureLoadOptions pipelineLoadOptions(const PipelineOptions& options);

/// Runs the pipeline. The verdict profile is chosen from the captures first (search/sweep_profile.hpp),
/// and the result and the progress say which one and why. `T_initial` is the start (the caller resolves --initial, the capture's guess, or
/// a perturbation). Data errors (empty cloud, camera model whose size disagrees with the image,
/// unreadable files) throw mfcalib::Error; a run that cannot be trusted returns converged = false.
PipelineRun runPipeline(const std::vector<Capture>& captures, const Isometry3d& T_initial, const PipelineOptions& options,
                        const ProgressFn& progress = {});

/// One capture made ready for registration (exposed for the benchmark and tests). `warnings` gets
/// plain-language notes (no intensity, no LiDAR model, ...); `timings` the stage times.
CalibrationView prepareView(const Capture& capture, const Image8& image, const PipelineOptions& options,
                            std::vector<std::string>* warnings, std::vector<StageTiming>* timings,
                            const ProgressFn& progress = {});

}  // namespace mfcalib::calib
