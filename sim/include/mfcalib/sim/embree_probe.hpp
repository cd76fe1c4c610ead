#pragma once
// Embree alone on the simulator's own rays: the hardware limit the LiDAR simulator is measured
// against (docs/performance.md). The rays are those simulateLidar traces for blocks of consecutive
// pulses spread evenly over the integration time: central rays, sub-rays and probes in its layout
// and packets, and for the pulses its straddle test refines, the edge sub-rays it traces for them
// (all of them, or with local refinement those of the cells the edge may cross) as one batch
// each. They are packed once, then traced again and again as
//   - single rays (rtcIntersect1), every thread;
//   - 16-wide packets (rtcIntersect16), and 8-wide ones, every thread;
//   - Scene::intersect, the front end the simulator calls (packing, normals, uv and ids included).
// Each figure is rays per wall second over `min_seconds` or more of repeated passes.
#include <cstdint>

#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/scan_pattern.hpp"
#include "mfcalib/sim/scene.hpp"

namespace mfcalib::sim {

struct EmbreeProbeOptions {
  std::uint64_t pulses = 32768;     ///< pulses whose rays are traced (in blocks, below)
  std::uint64_t block_pulses = 512;  ///< consecutive pulses per block (a multiple of 16)
  double min_seconds = 0.5;         ///< per kind of query: passes are repeated until this much wall time
  void check() const;               ///< throws mfcalib::Error
};

struct EmbreeProbeResult {
  std::uint64_t pulses = 0, rays = 0;  ///< the ray set (one pass)
  std::uint64_t first_pass_rays = 0;   ///< of `rays`: the central rays, sub-rays and probes
  std::uint64_t pulses_refined = 0;    ///< pulses whose edge sub-rays are in the set
  double hit_fraction = 0.0;           ///< of the rays that hit something
  double single_rays_per_second = 0.0;
  double packet16_rays_per_second = 0.0;
  double packet8_rays_per_second = 0.0;
  double scene_intersect_rays_per_second = 0.0;
  int threads = 0;
};

/// The probe on `scene` for a simulation with these options (sub_rays, edge refinement's probes).
EmbreeProbeResult probeEmbree(const Scene& scene, const LidarModel& model, const ScanPattern& pattern,
                              const Isometry3d& T_world_lidar, const LidarSimOptions& sim,
                              const EmbreeProbeOptions& options = {});

}  // namespace mfcalib::sim
