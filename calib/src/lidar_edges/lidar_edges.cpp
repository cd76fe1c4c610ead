// The three LiDAR edge kinds, from the paper's two independent paths (lidar_edges.hpp).
#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <chrono>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <cmath>
#include <utility>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

namespace {

// A path's scratch (on a 30 s capture about 120 MB for the spherical image, 50-60 MB for the
// voxels), once freed, stays resident in the allocator's per-thread arenas, where the next path
// and the later stages, allocating from other arenas, do not reuse it: given back, the process's
// peak is the live data's plus one path's scratch.
void releaseFreedMemory() {
#ifdef __GLIBC__
  ::malloc_trim(0);
#endif
}

}  // namespace

void LidarEdgeOptions::check() const {
  const char* who = "LidarEdgeOptions";
  if (!(min_range >= 0.0)) throw Error(who, "min_range must be >= 0 m");
  if (!(max_range >= 0.0) || (max_range > 0.0 && max_range <= min_range))
    throw Error(who, "max_range must be 0 (no limit) or > min_range");
  if (min_points < 10) throw Error(who, "min_points must be >= 10");
  depth_continuous.check();
  spherical.check();
}

LidarEdgeResult extractLidarEdges(const PointCloud& cloud, const LidarEdgeOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  opt.check();
  if (cloud.empty()) throw Error("point cloud", "empty: no points to extract edges from");
  if (cloud.hasIntensity() && cloud.intensity.size() != cloud.size())
    throw Error("point cloud", "intensity has " + std::to_string(cloud.intensity.size()) +
                                   " values for " + std::to_string(cloud.size()) + " points");
  for (const auto& f : cloud.fields)
    if (f.values.size() != cloud.size())
      throw Error("point cloud", "field '" + f.name + "' has a wrong number of values");

  LidarEdgeResult res;
  res.input_points = cloud.size();
  const double rmin = opt.min_range, rmax = opt.max_range > 0.0 ? opt.max_range : INFINITY;
  // Two counts: exact in any order, so the parallel reduction is deterministic.
  using Counts = std::pair<std::size_t, std::size_t>;  // (not finite, out of range)
  const Counts counts = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 16), Counts{0, 0},
      [&](const tbb::blocked_range<std::size_t>& r, Counts c) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const auto& p = cloud.points[i];
          if (!p.allFinite()) {
            ++c.first;
            continue;
          }
          const double d = p.cast<double>().norm();
          if (!(d >= rmin && d <= rmax)) ++c.second;
        }
        return c;
      },
      [](Counts a, const Counts& b) { return Counts{a.first + b.first, a.second + b.second}; });
  res.nonfinite_points = counts.first;
  res.out_of_range_points = counts.second;
  const std::size_t valid = res.input_points - res.nonfinite_points - res.out_of_range_points;
  if (valid < opt.min_points)
    throw Error("point cloud", "only " + std::to_string(valid) + " valid points (" +
                                   std::to_string(res.nonfinite_points) + " not finite, " +
                                   std::to_string(res.out_of_range_points) +
                                   " out of range); at least " + std::to_string(opt.min_points) +
                                   " needed for edges");
  if (res.nonfinite_points > 0)
    res.warnings.push_back(std::to_string(res.nonfinite_points) + " points with NaN/Inf coordinates ignored");

  res.intensity_available = cloud.hasIntensity();
  SphericalEdgeOptions sph = opt.spherical;
  if (!res.intensity_available && sph.intensity.enabled) {
    sph.intensity.enabled = false;
    res.warnings.push_back("no intensity in the cloud: intensity edges switched off (depth edges still extracted)");
  }
  res.intensity_used = sph.intensity.enabled;
  const bool run_sph = sph.depth.enabled || sph.intensity.enabled;

  // The paper's two paths (Sec. III-A), one after the other: each is parallel inside, and run
  // concurrently their scratch memory would add up (about 120 MB for the spherical image and 55 MB
  // for the voxels of a 30 s capture). Each is deterministic.
  DepthContinuousResult dc;
  SphericalEdgeResult se;
  if (run_sph) se = extractSphericalEdges(cloud, sph, opt.min_range, opt.max_range);
  releaseFreedMemory();
  if (opt.depth_continuous.enabled)
    dc = extractDepthContinuousEdges(cloud, opt.depth_continuous, opt.min_range, opt.max_range);
  releaseFreedMemory();

  res.edges.points = std::move(dc.points);
  res.edges.points.insert(res.edges.points.end(), se.points.begin(), se.points.end());
  for (const auto& e : res.edges.points) ++res.counts[static_cast<int>(e.type)];
  res.planes_found = dc.stats.planes;
  res.depth_continuous = dc.stats;
  res.spherical = se.stats;

  auto& t = res.timings;
  t.voxelize_s = dc.stats.voxelize_s;
  t.planes_s = dc.stats.planes_s;
  t.lines_s = dc.stats.edges_s;
  t.depth_continuous_s = t.voxelize_s + t.planes_s + t.lines_s;
  t.image_s = se.stats.image_s;
  t.depth_discontinuous_s = se.stats.depth_s;
  t.intensity_s = se.stats.intensity_s;
  t.points_s = se.stats.points_s;
  t.spherical_s = t.image_s + t.depth_discontinuous_s + t.intensity_s + t.points_s;

  const bool enabled[kNumEdgeTypes] = {opt.depth_continuous.enabled, sph.depth.enabled,
                                       sph.intensity.enabled};
  for (int k = 0; k < kNumEdgeTypes; ++k)
    if (enabled[k] && res.counts[k] == 0)
      res.warnings.push_back("no " + edgeTypeName(static_cast<EdgeType>(k)) + " edges found");
  t.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace mfcalib::calib
