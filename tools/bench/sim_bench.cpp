// The simulator's part of the benchmark (benchmark.hpp): Embree alone on the scene's rays, then
// `mfcalib simulate` on it, then Embree alone again, in the same run.
#include <chrono>

#include "bench/internal.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/scan_pattern.hpp"
#include "mfcalib/sim/scene.hpp"

namespace mfcalib::bench::detail {

SceneBench benchScene(const std::filesystem::path& file, const BenchOptions& o, const std::filesystem::path& capture_dir,
                      PeakMemory& memory, const Log& log) {
  SceneBench b;
  b.scene = file;
  const LidarModel& model = lidarModel(o.lidar_model);
  // The scene is loaded for each probe and dropped before the simulation, whose peak memory is
  // its own.
  auto probe = [&] {
    const sim::Scene scene = sim::Scene::load(file);
    b.triangles = scene.stats().triangles;
    const auto pattern = sim::ScanPattern::create(model);
    return sim::probeEmbree(scene, model, *pattern, scene.rig().T_world_lidar, o.lidar, o.probe);
  };
  say(log, "embree alone on " + file.filename().string() + "'s rays");
  b.raw = probe();
  say(log, "simulating " + file.filename().string() + " into " + capture_dir.string());
  sim::SimulateOptions so;
  so.scene = file;
  so.output_dir = capture_dir;
  so.lidar_model = o.lidar_model;
  so.lidar = o.lidar;
  so.camera.enabled = o.camera;
  so.camera.width = o.width;
  so.camera.height = o.height;
  so.render.samples_per_pixel = o.samples_per_pixel;
  so.render.seed = o.lidar.seed;
  memory.reset();
  const auto t0 = std::chrono::steady_clock::now();
  const sim::SimulateResult r = sim::simulateCapture(so);
  b.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  b.peak_mb = memory.peakMb();
  b.pulses = r.pulses;
  b.rays = r.rays_traced;
  b.points = r.points;
  b.pulses_refined = r.pulses_refined;
  b.pulses_refined_settled = r.pulses_refined_settled;
  b.edge_rays_traced = r.edge_rays_traced;
  b.lidar_wall_s = r.lidar_seconds;
  b.pulses_per_second = r.lidar_pulses_per_second;
  b.rays_per_second = r.lidar_rays_per_second;
  const sim::LidarStageSeconds& s = r.lidar_stages;
  if (s.trace > 0) b.trace_rays_per_second = static_cast<double>(b.rays) / s.trace * b.raw.threads;
  say(log, "embree alone on " + file.filename().string() + "'s rays, again");
  b.raw_after = probe();
  b.packet16_rays_per_second = 0.5 * (b.raw.packet16_rays_per_second + b.raw_after.packet16_rays_per_second);
  if (b.raw.packet16_rays_per_second > 0) b.probe_drift = b.raw_after.packet16_rays_per_second / b.raw.packet16_rays_per_second;
  if (b.packet16_rays_per_second > 0) b.fraction_of_packet_rate = b.rays_per_second / b.packet16_rays_per_second;
  b.stages = {{"load scene", r.load_seconds, false, -1.0},
              {"pattern", s.pattern, true, -1.0},
              {"beam", s.beam, true, -1.0},
              {"trace", s.trace, true, -1.0},
              {"echo", s.echo, true, -1.0},
              {"write cloud (streamed)", s.write, true, -1.0},
              {"camera", r.camera_seconds, false, -1.0},
              {"write other files", r.write_seconds, false, -1.0}};
  return b;
}

}  // namespace mfcalib::bench::detail
