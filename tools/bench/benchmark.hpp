#pragma once
// The benchmark behind `mfcalib bench` (docs/performance.md): per scene, in one run,
//   1. Embree alone on the simulator's own rays (sim/embree_probe.hpp): single rays and packets;
//   2. the simulator on that scene (`mfcalib simulate`'s simulateCapture): pulses/s, rays/s, the
//      fraction of the raw 16-wide packet rate, thread-seconds per LiDAR stage, the camera, the
//      writing, and the peak memory;
//   then Embree alone again on the same rays: the fraction is taken against the mean of the two
//   probes, and their ratio says how steady the machine was meanwhile (on a shared VM the rates
//   of the same work vary by 2-3x from minute to minute);
//   3. optionally `mfcalib calibrate` on the capture just simulated (and on given captures): wall
//      time per stage (the calibrator's own timings) and the peak memory between its stages.
// Rates measured in the same run are compared with each other, so the fraction is robust to the
// machine's load; absolute figures are given with the load average they were taken at.
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/sim/embree_probe.hpp"
#include "mfcalib/sim/simulate.hpp"

namespace mfcalib::bench {

struct BenchOptions {
  std::vector<std::filesystem::path> scenes;    ///< .glb/.gltf scenes to simulate
  std::vector<std::filesystem::path> captures;  ///< existing capture folders to calibrate
  std::string lidar_model = "avia";
  sim::LidarSimOptions lidar;          ///< integration_time_s, sub_rays, edge_sub_rays, seed, ...
  bool camera = true;                  ///< render the camera image (1280 x 1024 at 16 spp by default)
  int width = 1280, height = 1024, samples_per_pixel = 16;
  sim::EmbreeProbeOptions probe;
  bool calibrate = false;              ///< also calibrate each simulated capture
  double perturb_deg = 5.0, perturb_cm = 10.0;  ///< the calibrations' start: ground truth perturbed
  std::uint64_t perturb_seed = 1;
  std::filesystem::path work_dir;      ///< captures and results go here (kept); empty: a temporary folder, removed
  void check() const;                  ///< throws mfcalib::Error
};

/// Peak resident memory while a stage ran (kernel's VmHWM, reset at the stage's start).
struct StageFigure {
  std::string stage;
  double seconds = 0.0;       ///< wall, or thread-seconds where `thread_seconds`
  bool thread_seconds = false;
  double peak_mb = -1.0;      ///< < 0: not measured
};

struct SceneBench {
  std::filesystem::path scene;
  std::size_t triangles = 0;
  sim::EmbreeProbeResult raw;        ///< Embree alone, before the simulation
  sim::EmbreeProbeResult raw_after;  ///< the same, after it
  double packet16_rays_per_second = 0.0;  ///< the mean of the two probes' 16-wide packet rates
  double probe_drift = 0.0;               ///< raw_after / raw packet16 rate (1: a steady machine)
  std::uint64_t pulses = 0, rays = 0, points = 0, pulses_refined = 0;
  std::uint64_t pulses_refined_settled = 0;  ///< of those, settled before all edge sub-rays
  std::uint64_t edge_rays_traced = 0;  ///< of rays, the refined pulses' edge sub-rays
  double lidar_wall_s = 0.0, pulses_per_second = 0.0, rays_per_second = 0.0;
  double fraction_of_packet_rate = 0.0;  ///< rays_per_second / packet16_rays_per_second
  /// Rays per thread-second of the trace stage times the threads: Scene::intersect inside the
  /// simulator, refinement rays included (the probes trace only each pulse's first rays).
  double trace_rays_per_second = 0.0;
  double wall_s = 0.0;                   ///< the whole simulateCapture
  double peak_mb = -1.0;                 ///< during simulateCapture
  std::vector<StageFigure> stages;       ///< pattern, beam, trace, echo, write (thread-s), camera, files
};

struct CalibrateBench {
  std::filesystem::path capture;
  std::size_t points = 0;
  bool converged = false;
  double rotation_error_deg = -1.0, translation_error_cm = -1.0;  ///< < 0: no ground truth
  double wall_s = 0.0, peak_mb = -1.0;
  double to_result_s = 0.0;  ///< wall from the start of reading to result.json written (before the pictures)
  std::vector<StageFigure> stages;  ///< read, the calibrator's timings, write, pictures
};

struct BenchReport {
  int threads = 0;
  double load_average = -1.0;  ///< 1-minute load average at the start
  bool memory_per_stage = false;  ///< VmHWM could be reset (/proc/self/clear_refs)
  std::vector<SceneBench> scenes;
  std::vector<CalibrateBench> calibrations;
};

/// Runs the benchmark. `log` (may be empty) gets one line per step as it starts.
BenchReport runBench(const BenchOptions& options, const std::function<void(const std::string&)>& log = {});

std::string reportJson(const BenchReport& report);
/// Plain-text tables (one line per scene, then the stages).
std::string reportTable(const BenchReport& report);

}  // namespace mfcalib::bench
