// The calibrator's part of the benchmark (benchmark.hpp): what `mfcalib calibrate` does, stage by
// stage, with the peak memory between the stages. The stage times are the calibrator's own
// (CalibrationResult::timings, result.json "timings"); the peaks are taken between its progress
// events, which close the stages in this order: LiDAR edges (with reading the image), image edges,
// beam correction (the points' selection), coarse, and the fine stage (matching, optimisation,
// covariance) up to the result.
#include <chrono>
#include <map>
#include <variant>

#include "bench/internal.hpp"
#include "mfcalib/calib/io/overlay.hpp"
#include "mfcalib/calib/io/result_json.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::bench::detail {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The window (named after its last stage) that a calibrator timing belongs to.
std::string windowOf(const std::string& stage) {
  if (stage == "read_image" || stage == "lidar_edges") return "lidar_edges";
  if (stage == "image_edges" || stage == "beam_correction" || stage == "coarse") return stage;
  return "fine";
}

}  // namespace

CalibrateBench benchCalibrate(const std::filesystem::path& dir, const BenchOptions& o, const std::filesystem::path& out,
                              PeakMemory& memory, const Log& log) {
  CalibrateBench b;
  b.capture = dir;
  say(log, "calibrating " + dir.string());
  const calib::PipelineOptions options;
  const auto t_all = Clock::now();
  memory.reset();
  auto t = Clock::now();
  std::vector<Capture> captures;
  captures.push_back(loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(options)));
  const Capture& c = captures.front();
  b.points = c.cloud.size();
  b.stages.push_back({"read capture", since(t), false, memory.peakMb()});
  Isometry3d T0;
  if (c.ground_truth) T0 = applyPerturbation(c.ground_truth->T_camera_lidar,
                                             makePerturbation(o.perturb_deg, o.perturb_cm / 100.0, o.perturb_seed));
  else if (c.initial) T0 = c.initial->T_camera_lidar;
  else throw Error(dir, "the capture has neither a ground truth nor an initial extrinsic to start from");

  // Peaks per window: each progress event that closes a stage records the peak since the last one.
  std::map<std::string, double> peak;
  memory.reset();
  const calib::ProgressFn progress = [&](const calib::ProgressEvent& e) {
    const char* window = std::holds_alternative<calib::progress::LidarEdgesFound>(e)  ? "lidar_edges"
                         : std::holds_alternative<calib::progress::ImageEdgesFound>(e) ? "image_edges"
                         : std::holds_alternative<calib::progress::PointsSelected>(e)  ? "beam_correction"
                         : std::holds_alternative<calib::progress::CoarseFinished>(e)  ? "coarse"
                                                                                       : nullptr;
    if (window == nullptr) return;
    peak[window] = std::max(peak[window], memory.peakMb());
    memory.reset();
  };
  const calib::PipelineRun run = calib::runPipeline(captures, T0, options, progress);
  peak["fine"] = std::max(peak["fine"], memory.peakMb());
  const calib::CalibrationResult& r = run.result;
  for (const calib::StageTiming& s : r.timings) {
    if (s.stage == "total") continue;
    const auto w = peak.find(windowOf(s.stage));
    b.stages.push_back({s.stage, s.seconds, false, w == peak.end() ? -1.0 : w->second});
  }
  memory.reset();
  t = Clock::now();
  calib::writeCalibrationOutputs(out, r);
  b.stages.push_back({"write result", since(t), false, memory.peakMb()});
  b.to_result_s = since(t_all);
  memory.reset();
  t = Clock::now();
  for (std::size_t i = 0; i < run.views.size(); ++i)
    calib::writePictures(out, "", run.images[i], run.views[i], run.diagnostics[i], &captures[i].cloud, T0,
                         r.T_camera_lidar);
  b.stages.push_back({"pictures", since(t), false, memory.peakMb()});
  b.wall_s = since(t_all);
  for (const StageFigure& s : b.stages) b.peak_mb = std::max(b.peak_mb, s.peak_mb);
  b.converged = r.converged;
  if (r.error_final) {
    b.rotation_error_deg = r.error_final->rotation_deg;
    b.translation_error_cm = r.error_final->translation_cm;
  }
  return b;
}

}  // namespace mfcalib::bench::detail
