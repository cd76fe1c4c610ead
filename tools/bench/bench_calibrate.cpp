// bench_calibrate CAPTURE [CAPTURE...]: wall time of each calibration stage on real or simulated
// captures (load, LiDAR edges, image edges, beam correction, coarse, matching, optimisation,
// covariance), and the verdict. Figures go to docs/calibrator.md.
#include <chrono>
#include <iomanip>
#include <iostream>

#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

int main(int argc, char** argv) {
  using namespace mfcalib;
  if (argc < 2) {
    std::cerr << "usage: bench_calibrate CAPTURE [CAPTURE...]   (uses the captures' initial extrinsic, or the ground truth\n"
                 "       perturbed by 5 deg / 10 cm when there is none)\n";
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Capture> captures;
    for (int i = 1; i < argc; ++i) captures.push_back(loadCapture(readCaptureManifest(argv[i])));
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Capture& c = captures.front();
    Isometry3d T0;
    if (c.initial) T0 = c.initial->T_camera_lidar;
    else if (c.ground_truth) T0 = applyPerturbation(c.ground_truth->T_camera_lidar, makePerturbation(5.0, 0.10, 1));
    else throw Error(c.manifest.dir, "capture has neither an initial extrinsic nor a ground truth");
    calib::PipelineOptions options;
    const calib::PipelineRun run = calib::runPipeline(captures, T0, options);
    const calib::CalibrationResult& r = run.result;
    std::size_t points = 0;
    for (const auto& cap : captures) points += cap.cloud.size();
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "captures " << captures.size() << ", points " << points << ", image " << c.image_width << "x" << c.image_height
              << "\n";
    std::cout << "  load                 " << load_s << " s\n";
    for (const auto& t : r.timings) std::cout << "  " << std::left << std::setw(20) << t.stage << " " << t.seconds << " s\n";
    std::cout << "  pipeline total       " << r.total_seconds << " s (end to end with loading " << load_s + r.total_seconds
              << " s)\n";
    std::cout << "  rounds " << r.iterations << ", matches " << r.matches << ", converged " << (r.converged ? "yes" : "no")
              << (r.converged ? "" : " (" + calib::failureReasonName(r.failure) + ")") << "\n";
    if (r.error_final)
      std::cout << "  error vs ground truth " << r.error_final->rotation_deg << " deg / " << r.error_final->translation_cm << " cm\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "bench_calibrate: " << e.what() << "\n";
    return 1;
  }
}
