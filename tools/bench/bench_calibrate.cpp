// bench_calibrate [--fields all|calib] CAPTURE [CAPTURE...]: wall time of each stage of what
// `mfcalib calibrate` does, in its order: read the cloud, the capture checks, the image, LiDAR edges
// (and, from a second run of the extractor, its sub-stages by edge type), image edges, beam
// correction, coarse, matching, optimisation, covariance, and writing the results and pictures.
// --fields calib loads only x y z, intensity and the ring field (what the calibrator reads);
// all (the default) loads every field, as `mfcalib calibrate` does today. The process start
// (shared libraries) is not seen from inside: time `mfcalib --version`. Figures: docs/performance.md.
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "mfcalib/calib/io/result_json.hpp"
#include "mfcalib/calib/io/overlay.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void row(const std::string& stage, double s, const std::string& note = "") {
  std::cout << "  " << std::left << std::setw(34) << stage << std::right << std::setw(7) << s << " s"
            << (note.empty() ? "" : "  " + note) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mfcalib;
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  bool calib_fields = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--fields") == 0 && i + 1 < argc) calib_fields = std::strcmp(argv[++i], "calib") == 0;
    else dirs.push_back(argv[i]);
  }
  if (dirs.empty()) {
    std::cerr << "usage: bench_calibrate [--fields all|calib] CAPTURE [CAPTURE...]   (uses the captures' initial\n"
                 "       extrinsic, or the ground truth perturbed by 5 deg / 10 cm (seed 1) when there is none)\n";
    return 2;
  }
  try {
    std::cout << std::fixed << std::setprecision(3);
    calib::PipelineOptions options;
    CaptureLoadOptions load;
    if (calib_fields) load.cloud_fields = std::vector<std::string>{"intensity", options.lidar_edges.spherical.image.ring_field};
    std::cout << "fields loaded: " << (calib_fields ? "x y z intensity " + options.lidar_edges.spherical.image.ring_field : "all")
              << "\n";
    const auto t_all = Clock::now();
    std::vector<Capture> captures;
    for (const auto& d : dirs) {
      const CaptureManifest m = readCaptureManifest(d);
      PointCloudReadOptions ro;
      ro.fields = load.cloud_fields;
      auto t = Clock::now();
      const PointCloud alone = readPointCloud(m.resolve(m.cloud), ro);
      const double read_s = since(t);
      row("read cloud (alone)", read_s, std::to_string(alone.size()) + " points, " +
                                            std::to_string(alone.fields.size()) + " extra fields");
      t = Clock::now();
      captures.push_back(loadCapture(m, load));
      const double capture_s = since(t);
      row("loadCapture", capture_s, "of which checks, camera, image header ~" +
                                        std::to_string(capture_s - read_s).substr(0, 5) + " s");
    }
    const double load_s = since(t_all);
    const Capture& c = captures.front();
    Isometry3d T0;
    if (c.initial) T0 = c.initial->T_camera_lidar;
    else if (c.ground_truth) T0 = applyPerturbation(c.ground_truth->T_camera_lidar, makePerturbation(5.0, 0.10, 1));
    else throw Error(c.manifest.dir, "capture has neither an initial extrinsic nor a ground truth");

    const calib::PipelineRun run = calib::runPipeline(captures, T0, options);
    const calib::CalibrationResult& r = run.result;
    for (const auto& s : r.timings) row(s.stage, s.seconds);

    // Outputs, as `mfcalib calibrate` writes them (into a scratch folder).
    const fs::path out = fs::temp_directory_path() / ("mfcalib_bench_calibrate_" + std::to_string(::getpid()));
    auto t = Clock::now();
    calib::writeCalibrationOutputs(out, r);
    row("write result.json, extrinsic", since(t));
    t = Clock::now();
    calib::writePictures(out, "", run.images[0], run.views[0], run.diagnostics[0], nullptr, T0, r.T_camera_lidar);
    row("pictures: edge overlays, matches", since(t));
    t = Clock::now();
    calib::writePictures(out, "", run.images[0], run.views[0], run.diagnostics[0], &captures[0].cloud, T0,
                         r.T_camera_lidar);
    const double pictures_s = since(t);
    row("pictures with the cloud", pictures_s,
        "(+ depth overlays, colored_cloud.ply " + std::to_string(fs::file_size(out / "colored_cloud.ply") >> 20) + " MB)");
    fs::remove_all(out);
    const double total = load_s + r.total_seconds + pictures_s;
    row("end to end (load, pipeline, pictures)", total, "without the process start");

    // The LiDAR edge extractor again, for its sub-stages (the two paths run concurrently).
    const calib::LidarEdgeResult le = calib::extractLidarEdges(captures[0].cloud, options.lidar_edges);
    const calib::LidarEdgeTimings& lt = le.timings;
    std::cout << "LiDAR edges, second run: " << lt.total_s << " s\n";
    row("depth-continuous: voxelize", lt.voxelize_s);
    row("depth-continuous: planes", lt.planes_s);
    row("depth-continuous: lines", lt.lines_s, std::to_string(le.count(calib::EdgeType::kDepthContinuous)) + " edge points");
    row("spherical: image", lt.image_s);
    row("spherical: depth-discontinuous", lt.depth_discontinuous_s,
        std::to_string(le.count(calib::EdgeType::kDepthDiscontinuous)) + " edge points");
    row("spherical: intensity", lt.intensity_s, std::to_string(le.count(calib::EdgeType::kIntensity)) + " edge points");
    row("spherical: points", lt.points_s);

    std::cout << "rounds " << r.iterations << ", matches " << r.matches << ", converged " << (r.converged ? "yes" : "no")
              << (r.converged ? "" : " (" + calib::failureReasonName(r.failure) + ")") << "\n";
    if (r.error_final)
      std::cout << "error vs ground truth " << r.error_final->rotation_deg << " deg / " << r.error_final->translation_cm
                << " cm\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "bench_calibrate: " << e.what() << "\n";
    return 1;
  }
}
