// Embree's throughput on the simulator's rays (embree_probe.hpp).
#include "mfcalib/sim/embree_probe.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "lidar/lidar_internal.hpp"
#include "scene/embree_rays.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {
namespace {

using Clock = std::chrono::steady_clock;

/// Runs pass() until min_seconds have gone by; returns passes per second.
template <class Pass>
double passesPerSecond(double min_seconds, Pass pass) {
  const auto t0 = Clock::now();
  int passes = 0;
  double elapsed = 0.0;
  do {
    pass();
    ++passes;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (elapsed < min_seconds);
  return passes / elapsed;
}

/// Lane k of a packet as Scene::intersect packs it (scene/embree_rays.hpp).
void setRay(RTCRayHitNt<16>& p, int k, const Ray& r) {
  detail::packRay(p.ray, static_cast<std::size_t>(k), r, r.direction.normalized());
  detail::clearHit(p.hit, static_cast<std::size_t>(k));
}

/// A lane that Embree skips (tnear > tfar), for the unused lanes of a packet.
void setInactive(RTCRayHitNt<16>& p, int k) {
  detail::deactivateLane(p.ray, static_cast<std::size_t>(k));
  detail::clearHit(p.hit, static_cast<std::size_t>(k));
}

/// A packet's valid mask: Embree reads it with aligned vector loads.
struct alignas(64) Valid16 {
  int lane[16];
};

}  // namespace

void EmbreeProbeOptions::check() const {
  if (pulses < 16) throw Error("embree probe: pulses must be at least 16");
  if (block_pulses < 16 || block_pulses % 16 != 0) throw Error("embree probe: block_pulses must be a multiple of 16");
  if (!(min_seconds >= 0.0) || !std::isfinite(min_seconds)) throw Error("embree probe: min_seconds must be >= 0");
}

EmbreeProbeResult probeEmbree(const Scene& scene, const LidarModel& model, const ScanPattern& pattern,
                              const Isometry3d& T_world_lidar, const LidarSimOptions& sim,
                              const EmbreeProbeOptions& options) {
  options.check();
  sim.check();
  const SceneRayCaster caster(scene);
  const detail::LidarContext c = detail::makeLidarContext(caster, model, pattern, T_world_lidar, sim);
  // The rays: per group of 16 pulses, the simulator's layout (the same array Scene::intersect gets).
  const std::uint64_t total = std::max<std::uint64_t>(pattern.pulseCount(sim.integration_time_s), 16);
  const std::uint64_t blocks = std::max<std::uint64_t>(1, options.pulses / options.block_pulses);
  const std::uint64_t block = std::min(options.block_pulses, total);
  std::vector<Ray> rays;
  std::vector<std::size_t> group_begin;  // where each group's rays start
  detail::LidarScratch s;
  detail::prepareScratch(c, s);
  EmbreeProbeResult r;
  std::uint64_t blocked = 0, edge_rays = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t start = sim.first_pulse + (total - block) * b / std::max<std::uint64_t>(1, blocks - 1);
    for (std::uint64_t first = start; first < start + block; first += 16) {
      PulseDirection pulses[16];
      std::uint64_t indices[16];
      const int n = detail::groupPulses(c, first, std::min(first + 16, start + block), pulses, indices, &blocked);
      if (n == 0) continue;
      const std::size_t count = detail::groupRays(c, pulses, indices, n, s);
      group_begin.push_back(rays.size());
      rays.insert(rays.end(), s.rays.begin(), s.rays.begin() + static_cast<std::ptrdiff_t>(count));
      r.pulses += static_cast<std::uint64_t>(n);
      if (!c.refine) continue;
      // The pulses the simulator refines, by its own test on these rays' hits, add their edge
      // sub-rays as one batch each, as runTask traces them.
      caster.intersect(s.rays.data(), s.hits.data(), count);
      const int stride = detail::groupStride(c);
      for (int k = 0; k < n; ++k) {
        const std::size_t base = static_cast<std::size_t>(n) + static_cast<std::size_t>(k) * stride;
        if (!detail::straddlesEdge(c, s.rays[static_cast<std::size_t>(k)], s.hits[static_cast<std::size_t>(k)],
                                   s.rays.data() + base, s.hits.data() + base, stride))
          continue;
        int n_edge = 0;
        if (c.local) {
          n_edge = detail::localEdgeSelection(c, indices[k], s.rays[static_cast<std::size_t>(k)],
                                              s.hits[static_cast<std::size_t>(k)], s.rays.data() + base,
                                              s.hits.data() + base, s);
          detail::localEdgeRays(c, pulses[k], indices[k], n_edge, s);
        } else {
          n_edge = detail::edgeRays(c, pulses[k], indices[k], s);
        }
        group_begin.push_back(rays.size());
        rays.insert(rays.end(), s.edge_rays.begin(), s.edge_rays.begin() + n_edge);
        edge_rays += static_cast<std::uint64_t>(n_edge);
        ++r.pulses_refined;
      }
    }
  }
  group_begin.push_back(rays.size());
  r.rays = rays.size();
  r.first_pass_rays = r.rays - edge_rays;
  // The threads the parallel loops below may use: the arena's, or fewer under a global_control.
  r.threads = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
  auto* rtc = static_cast<RTCScene>(scene.embreeScene());

  // Packets as Scene::intersect cuts each group's array: 16 (or 8) consecutive rays, the last one short.
  auto packets = [&](int width) {
    std::vector<RTCRayHitNt<16>> p;
    std::vector<Valid16> valid;
    for (std::size_t g = 0; g + 1 < group_begin.size(); ++g) {
      for (std::size_t i = group_begin[g]; i < group_begin[g + 1]; i += static_cast<std::size_t>(width)) {
        p.emplace_back();
        valid.emplace_back();
        for (int k = 0; k < 16; ++k) {
          const std::size_t j = i + static_cast<std::size_t>(k);
          const bool on = k < width && j < group_begin[g + 1];
          valid.back().lane[k] = on ? -1 : 0;
          if (on) setRay(p.back(), k, rays[j]);
          else setInactive(p.back(), k);
        }
      }
    }
    return std::make_pair(std::move(p), std::move(valid));
  };
  const auto [p16, v16] = packets(16);
  const auto [p8, v8] = packets(8);
  std::atomic<std::uint64_t> hits{0};
  auto tracePackets = [&](const std::vector<RTCRayHitNt<16>>& src, const std::vector<Valid16>& valid,
                          int width, bool count_hits) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, src.size(), 64), [&](const tbb::blocked_range<std::size_t>& br) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(64) RTCRayHitNt<16> work;
      std::uint64_t h = 0;
      for (std::size_t i = br.begin(); i != br.end(); ++i) {
        std::memcpy(static_cast<void*>(&work), &src[i], sizeof(work));
        if (width == 16) {
          rtcIntersect16(valid[i].lane, rtc, &ctx, reinterpret_cast<RTCRayHit16*>(&work));
        } else {
          // The first 8 lanes of a 16-wide SoA block are an 8-wide block's layout only lane by lane,
          // so the 8-wide packet is copied into its own layout.
          alignas(32) RTCRayHit8 w8;
          for (int k = 0; k < 8; ++k) {
            w8.ray.org_x[k] = work.ray.org_x[k];
            w8.ray.org_y[k] = work.ray.org_y[k];
            w8.ray.org_z[k] = work.ray.org_z[k];
            w8.ray.dir_x[k] = work.ray.dir_x[k];
            w8.ray.dir_y[k] = work.ray.dir_y[k];
            w8.ray.dir_z[k] = work.ray.dir_z[k];
            w8.ray.tnear[k] = work.ray.tnear[k];
            w8.ray.tfar[k] = work.ray.tfar[k];
            w8.ray.time[k] = 0.0f;
            w8.ray.mask[k] = work.ray.mask[k];
            w8.ray.id[k] = work.ray.id[k];
            w8.ray.flags[k] = 0;
            w8.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            w8.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
          }
          rtcIntersect8(valid[i].lane, rtc, &ctx, &w8);
          for (int k = 0; k < 8; ++k) work.hit.geomID[k] = w8.hit.geomID[k];
        }
        if (count_hits)
          for (int k = 0; k < 16; ++k) h += valid[i].lane[k] != 0 && work.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
      }
      if (count_hits) hits += h;
    });
  };
  const double n = static_cast<double>(r.rays);
  tracePackets(p16, v16, 16, true);  // warm-up, and the hit count
  r.hit_fraction = n > 0 ? static_cast<double>(hits.load()) / n : 0.0;
  r.packet16_rays_per_second = n * passesPerSecond(options.min_seconds, [&] { tracePackets(p16, v16, 16, false); });
  r.packet8_rays_per_second = n * passesPerSecond(options.min_seconds, [&] { tracePackets(p8, v8, 8, false); });

  std::vector<RTCRayHit> singles(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    detail::packRay(singles[i].ray, rays[i], rays[i].direction.normalized());
    detail::clearHit(singles[i].hit);
  }
  r.single_rays_per_second = n * passesPerSecond(options.min_seconds, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, singles.size(), 1024), [&](const tbb::blocked_range<std::size_t>& br) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      for (std::size_t i = br.begin(); i != br.end(); ++i) {
        RTCRayHit q = singles[i];
        rtcIntersect1(rtc, &ctx, &q);
      }
    });
  });

  std::vector<Hit> out(rays.size());
  r.scene_intersect_rays_per_second = n * passesPerSecond(options.min_seconds, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, group_begin.size() - 1, 8), [&](const tbb::blocked_range<std::size_t>& br) {
      for (std::size_t g = br.begin(); g != br.end(); ++g)
        scene.intersect(rays.data() + group_begin[g], out.data() + group_begin[g], group_begin[g + 1] - group_begin[g]);
    });
  });
  return r;
}

}  // namespace mfcalib::sim
