// How many surfaces a ray crosses in the scene, from a few hundred probe rays, so that a scene
// whose rays would cost without bound is refused before it is simulated. A BVH makes a dense mesh
// cheap, not stacked copies of one: a 178 KB file instancing one mesh 2000 times at the same place
// made every ray cross 4000 surfaces, and 12,000 LiDAR pulses and a 64 x 48 image took 32 s.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mfcalib/core/error.hpp"
#include "scene/internal.hpp"

namespace mfcalib::sim::detail {
namespace {

constexpr unsigned kProbeDirections = 128;  // per origin, on a Fibonacci sphere
// Per ray, counting stops there: enough to decide (16 times the limit on the mean), little enough
// that a pathological scene is refused quickly.
constexpr std::uint32_t kCountCap = 4096;

/// The intersection context of a probe ray; Embree hands it to the filter.
struct ProbeContext {
  RTCIntersectContext ctx;  // first member: the filter receives a pointer to it
  std::uint32_t surfaces = 0;
};

// Counts every surface a ray meets and rejects it, so that traversal goes on to the next.
void countAndReject(const RTCFilterFunctionNArguments* args) {
  auto* probe = reinterpret_cast<ProbeContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    if (probe->surfaces >= kCountCap) continue;  // accept: the count is high enough to decide
    ++probe->surfaces;
    args->valid[i] = 0;
  }
}

void finish(const std::filesystem::path& file, double total, std::uint32_t worst, unsigned rays, SceneStats* stats) {
  stats->mean_surfaces_per_ray = rays > 0 ? total / rays : 0.0;
  stats->max_surfaces_per_ray = worst;
  if (stats->mean_surfaces_per_ray <= kMaxMeanSurfacesPerRay) return;
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "a ray crosses %.0f surfaces on average (%u at most, over %u probe rays from the sensors and the "
                "scene's centre; at most %.0f): copies of geometry stacked in one place?",
                stats->mean_surfaces_per_ray, worst, rays, kMaxMeanSurfacesPerRay);
  throw Error(file, buf);
}

}  // namespace

void checkRayCost(const std::filesystem::path& file, const SceneData& d, RTCScene scene, SceneStats* stats) {
  std::vector<Eigen::Vector3f> origins = {d.bounds.center()};
  if (d.rig_has_lidar) origins.push_back(d.rig.T_world_lidar.translation().cast<float>());
  if (d.rig_has_camera) origins.push_back(d.rig.T_world_camera.translation().cast<float>());
  double total = 0.0;
  std::uint32_t worst = 0;
  unsigned rays = 0;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double decided = kMaxMeanSurfacesPerRay * static_cast<double>(kProbeDirections * origins.size());
  for (const Eigen::Vector3f& o : origins) {
    for (unsigned k = 0; k < kProbeDirections; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / kProbeDirections, r = std::sqrt(1.0 - z * z), phi = golden * k;
      ProbeContext probe;
      rtcInitIntersectContext(&probe.ctx);
      probe.ctx.filter = &countAndReject;
      RTCRayHit rh;
      rh.ray.org_x = o.x();
      rh.ray.org_y = o.y();
      rh.ray.org_z = o.z();
      rh.ray.dir_x = static_cast<float>(r * std::cos(phi));
      rh.ray.dir_y = static_cast<float>(r * std::sin(phi));
      rh.ray.dir_z = static_cast<float>(z);
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.time = 0.0f;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = 0;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &probe.ctx, &rh);
      total += probe.surfaces;
      worst = std::max(worst, probe.surfaces);
      ++rays;
      // Over the limit whatever the remaining rays cross: say so now (on the rays cast so far).
      if (total > decided) return finish(file, total, worst, rays, stats);
    }
  }
  finish(file, total, worst, rays, stats);
}

}  // namespace mfcalib::sim::detail
