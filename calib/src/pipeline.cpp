// The pipeline on capture folders (see pipeline.hpp).
#include "mfcalib/calib/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "common/option_json.hpp"
#include "common/timing.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::calib {

void PipelineOptions::check() const {
  lidar_edges.check();
  image_edges.check();
  verdict_profile.check();
  calibrator.check();
}


CaptureLoadOptions pipelineLoadOptions(const PipelineOptions& options) {
  CaptureLoadOptions load;
  load.cloud_fields = std::vector<std::string>{"intensity", options.lidar_edges.spherical.image.ring_field};
  // runPipeline decodes the whole image (readImage8) before anything is calibrated, and refuses a
  // damaged one there with the same message: decoding it here too would only do it twice.
  load.decode_image = false;
  return load;
}

namespace {

// A camera model made for another image size does not describe this image: calibrating with it
// would give a confident wrong answer. The exception: a size that is evidently a typo (the
// principal point fits the real image better and the image is not a uniformly scaled copy), which
// loadCapture already explains in its warning.
void checkCameraSize(const Capture& c, const std::string& name, std::vector<std::string>* warnings) {
  const bool mismatch = c.camera_stated_width > 0 &&
                        (c.camera_stated_width != c.image_width || c.camera_stated_height != c.image_height);
  bool typo = false;
  if (mismatch) {
    const CameraModel& k = c.camera.camera;
    const double sx = static_cast<double>(c.image_width) / c.camera_stated_width;
    const double sy = static_cast<double>(c.image_height) / c.camera_stated_height;
    const double d_actual = std::hypot(k.cx - (c.image_width - 1) / 2.0, k.cy - (c.image_height - 1) / 2.0);
    const double d_stated = std::hypot(k.cx - (c.camera_stated_width - 1) / 2.0, k.cy - (c.camera_stated_height - 1) / 2.0);
    typo = std::abs(sx - sy) > 1e-9 && d_actual < d_stated;
    if (typo)
      warnings->push_back(name + ": the camera file states " + std::to_string(c.camera_stated_width) + "x" +
                          std::to_string(c.camera_stated_height) + " but the image is " + std::to_string(c.image_width) + "x" +
                          std::to_string(c.image_height) + "; the principal point fits the image, so the stated size is taken "
                          "as a typo and the image size is used");
  }
  if (mismatch && !typo)
    throw Error(c.manifest.resolve(c.manifest.camera),
                "the camera model is " + std::to_string(c.camera_stated_width) + "x" + std::to_string(c.camera_stated_height) +
                    " but the image is " + std::to_string(c.image_width) + "x" + std::to_string(c.image_height) +
                    ": fix the intrinsics (or the size in the file) before calibrating");
}

// The beam: a user-given divergence wins, then the capture's custom beam, then its LiDAR model.
void chooseBeam(const Capture& c, const std::string& name, const BeamCorrectionOptions& beam_options, CalibrationView* view,
                std::vector<std::string>* warnings) {
  if (beam_options.beam) {
    view->beam = *beam_options.beam;
  } else if (c.manifest.custom_beam) {
    view->beam = *c.manifest.custom_beam;
  } else if (!c.manifest.lidar_model.empty()) {
    const LidarModel& m = lidarModel(c.manifest.lidar_model);
    view->beam = m.beam;
    view->range_sigma_m = m.range_sigma_m;
  } else if (beam_options.enabled) {
    warnings->push_back(name + ": no LiDAR model and no beam divergence given: depth-discontinuous edges are not "
                               "bias-corrected (give beam.divergence_vertical_deg/_horizontal_deg in --config)");
  }
}

LidarEdgeResult lidarEdgesOf(const Capture& c, const std::string& name, const LidarEdgeOptions& options,
                             std::vector<std::string>* warnings) {
  // Every enabled type is extracted whatever calibrator.use_types selects: the types share the
  // spherical image (a depth jump is not also an intensity edge), so extracting fewer would change
  // the selected ones, and `calibrate --edges int` would not replay `validate --configs int`.
  LidarEdgeOptions lo = options;
  if (!c.cloud.hasIntensity() && lo.spherical.intensity.enabled) {
    warnings->push_back(name + ": the cloud has no intensity field: intensity edges switched off, depth edges still used");
    lo.spherical.intensity.enabled = false;
  }
  LidarEdgeResult le;
  try {
    le = extractLidarEdges(c.cloud, lo);
  } catch (const Error& e) {
    // The extractor knows the cloud, not its file: name the file, as every refusal must.
    std::string m = e.what();
    const std::string prefix = "point cloud: ";
    if (m.rfind(prefix, 0) == 0) m = m.substr(prefix.size());
    throw Error(c.manifest.resolve(c.manifest.cloud), m, e.code());
  }
  return le;
}

}  // namespace

CalibrationView prepareView(const Capture& c, const Image8& image, const PipelineOptions& options,
                            std::vector<std::string>* warnings, std::vector<StageTiming>* timings, const ProgressFn& progress) {
  const std::string name = c.manifest.dir.string();
  CalibrationView v;
  v.name = name;
  if (c.cloud.empty()) throw Error(c.manifest.resolve(c.manifest.cloud), "the point cloud is empty");
  checkCameraSize(c, name, warnings);
  if (image.width != c.image_width || image.height != c.image_height)
    throw Error(c.manifest.resolve(c.manifest.image), "the image changed size between reading its header and its pixels");
  v.camera = c.camera.camera;

  chooseBeam(c, name, options.calibrator.beam, &v, warnings);

  auto t = std::chrono::steady_clock::now();
  LidarEdgeResult le = lidarEdgesOf(c, name, options.lidar_edges, warnings);
  timings->push_back({"lidar_edges", secondsSince(t)});
  for (const auto& w : le.warnings) warnings->push_back(name + ": " + w);
  v.lidar_edges = std::move(le.edges);
  {
    const SphericalEdgeStats& sp = le.spherical;
    const DepthContinuousStats& dc = le.depth_continuous;
    report(progress, progress::LidarEdgesFound{v.lidar_edges.points.size(),
                                               {le.count(EdgeType::kDepthContinuous), le.count(EdgeType::kDepthDiscontinuous),
                                                le.count(EdgeType::kIntensity)},
                                               c.cloud.size(), timings->back().seconds});
    report(progress, progress::LidarImageBuilt{imageGridName(sp.grid), sp.width, sp.height, sp.rings_estimated,
                                               options.lidar_edges.spherical.intensity.incidence_compensation, sp.ground_found,
                                               sp.ground_inlier_fraction});
    if (dc.plane_pairs > 0)
      report(progress, progress::PlanePairsJudged{dc.plane_pairs, dc.pairs_curved, dc.pairs_edge_on,
                                                  options.lidar_edges.depth_continuous.flatness.min_width,
                                                  options.lidar_edges.depth_continuous.min_apparent_width_deg,
                                                  dc.pairs_unrefitted,
                                                  options.lidar_edges.depth_continuous.drop_unrefitted});
  }


  t = std::chrono::steady_clock::now();
  ImageEdgeResult ie = extractImageEdges(image, options.image_edges);
  timings->push_back({"image_edges", secondsSince(t)});
  report(progress, progress::ImageEdgesFound{ie.edges.pixels.size(), ie.components, ie.components - ie.dropped_components,
                                             ie.noise_sigma, ie.canny_low, ie.canny_high, timings->back().seconds});
  if (ie.edges.pixels.empty()) warnings->push_back(name + ": the image has no edges (is it blank, one colour, or black?)");
  v.image_edges = std::move(ie.edges);
  return v;
}

PipelineRun runPipeline(const std::vector<Capture>& captures, const Isometry3d& T_initial, const PipelineOptions& options,
                        const ProgressFn& progress) {
  options.check();
  if (captures.empty()) throw Error("calibrate: no capture given");
  const auto t0 = std::chrono::steady_clock::now();
  const VerdictProfileChoice profile =
      chooseVerdictProfile(captures, options.verdict_profile, options.lidar_edges.spherical.image.ring_field);
  PipelineOptions effective = options;
  applyVerdictProfile(profile.profile, &effective.calibrator);
  report(progress, progress::VerdictProfileChosen{verdictProfileName(profile.profile), profile.automatic, profile.reason});
  PipelineRun run;
  std::vector<std::string> warnings;
  std::vector<StageTiming> timings;
  for (const auto& c : captures) {
    report(progress, progress::CaptureStarted{c.manifest.dir.string()});
    if (c.manifest.image.empty())
      throw Error(c.manifest.dir / "capture.yaml", "names no image: calibration needs the camera image (key 'image')");
    auto t = std::chrono::steady_clock::now();
    run.images.push_back(readImage8(c.manifest.resolve(c.manifest.image)));
    timings.push_back({"read_image", secondsSince(t)});
    run.views.push_back(prepareView(c, run.images.back(), options, &warnings, &timings, progress));
  }
  // The registration's result, completed with what the pipeline did before it: the effective
  // configuration (every stage's), the capture stages' timings and warnings, the error against
  // ground truth where the capture has one.
  run.result = calibrate(run.views, T_initial, effective.calibrator, progress, &run.diagnostics);
  CalibrationResult& r = run.result;
  r.options_json = optionsToJsonText(effective);
  r.verdict_profile = verdictProfileName(profile.profile);
  r.verdict_profile_automatic = profile.automatic;
  r.verdict_profile_reason = profile.reason;
  r.timings.insert(r.timings.begin(), timings.begin(), timings.end());
  r.warnings.insert(r.warnings.begin(), warnings.begin(), warnings.end());
  if (captures.front().ground_truth) {
    const Isometry3d& gt = captures.front().ground_truth->T_camera_lidar;
    r.error_initial = poseError(T_initial, gt);
    r.error_final = poseError(r.T_camera_lidar, gt);
  }
  r.total_seconds = secondsSince(t0);
  return run;
}

}  // namespace mfcalib::calib
