// Depth-continuous edges from plane pairs in voxels (depth_continuous_edges.hpp).
#include "mfcalib/calib/lidar_edges/depth_continuous_edges.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/huge_pages.hpp"
#include "lidar_edges/plane_pair_lines.hpp"

namespace mfcalib::calib {

void DepthContinuousOptions::check() const {
  const char* who = "DepthContinuousOptions";
  plane.check();
  if (!(voxel_size > 0.0)) throw Error(who, "voxel_size must be > 0 m");
  if (!(voxel_margin >= 0.0 && voxel_margin < 0.5 * voxel_size))
    throw Error(who, "voxel_margin must be in [0, voxel_size / 2)");
  if (!(min_angle_deg > 0.0 && min_angle_deg < max_angle_deg && max_angle_deg < 180.0))
    throw Error(who, "need 0 < min_angle_deg < max_angle_deg < 180");
  if (!(sample_step > 0.0 && sample_step < voxel_size))
    throw Error(who, "sample_step must be in (0, voxel_size) m");
  if (!(support_radius > 0.0)) throw Error(who, "support_radius must be > 0 m");
  if (min_support_points < 1) throw Error(who, "min_support_points must be >= 1");
  if (!(min_segment_length >= 0.0)) throw Error(who, "min_segment_length must be >= 0 m");
  if (!(refit_margin >= 0.0) || !(refit_margin_relative >= 0.0))
    throw Error(who, "refit_margin and refit_margin_relative must be >= 0");
  if (!(flatness.max_width > 0.0) || !(flatness.min_width >= 0.0) || !(flatness.max_bow > 0.0) ||
      !(flatness.min_radius > 0.0) || !(flatness.stretch > 0.0) || flatness.min_bin_points < 2)
    throw Error(who, "flatness: need max_width > 0, min_width >= 0, max_bow > 0, min_radius > 0, stretch > 0 (m), min_bin_points >= 2");
  if (!(min_apparent_width_deg >= 0.0 && min_apparent_width_deg < 10.0))
    throw Error(who, "min_apparent_width_deg must be in [0, 10) degrees");
  if (max_points != 0 && max_points < 1000) throw Error(who, "max_points must be 0 or >= 1000");
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Fixed blocks (not threads) so that the selection and its order never depend on scheduling.
constexpr std::size_t kBlock = 1 << 16;

struct SubsampledPoints {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity;  // 0 when the cloud has none
};

// Step 1. Range filter and pseudo-random subsampling: keep point i when hash(seed, i) falls under
// the quota (a stride would alias with the Livox's interleaved laser channels).
SubsampledPoints subsample(const PointCloud& cloud, const DepthContinuousOptions& opt, double min_range,
                           double max_range) {
  const bool has_i = cloud.hasIntensity();
  const double v = opt.voxel_size;
  const double rmin2 = min_range * min_range;
  const double rmax2 = max_range > 0.0 ? max_range * max_range : INFINITY;
  auto valid = [&](const Eigen::Vector3f& p) {
    if (!p.allFinite()) return false;
    const double r2 = p.cast<double>().squaredNorm();
    return r2 >= rmin2 && r2 <= rmax2 &&
           std::abs(p.x()) < kVoxelKeyLimit * v && std::abs(p.y()) < kVoxelKeyLimit * v &&
           std::abs(p.z()) < kVoxelKeyLimit * v;
  };
  const std::size_t n_in = cloud.points.size();
  const std::size_t nblocks = (n_in + kBlock - 1) / kBlock;
  std::vector<std::size_t> block_valid(nblocks, 0);
  tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t b) {
    for (std::size_t i = b * kBlock; i < std::min(n_in, (b + 1) * kBlock); ++i)
      block_valid[b] += valid(cloud.points[i]) ? 1 : 0;
  });
  std::size_t n_valid = 0;
  for (auto c : block_valid) n_valid += c;
  const double keep_fraction =
      (opt.max_points == 0 || n_valid <= opt.max_points) ? 1.0
                                                         : double(opt.max_points) / double(n_valid);
  const auto quota = static_cast<std::uint64_t>(keep_fraction * 18446744073709551615.0);
  auto kept = [&](std::size_t i) {
    return keep_fraction >= 1.0 || splitMix64(opt.seed * 0x9E3779B97F4A7C15ULL + i) <= quota;
  };
  std::vector<std::size_t> block_start(nblocks + 1, 0);
  std::vector<std::uint32_t> block_kept(nblocks, 0);
  tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t b) {
    for (std::size_t i = b * kBlock; i < std::min(n_in, (b + 1) * kBlock); ++i)
      block_kept[b] += (valid(cloud.points[i]) && kept(i)) ? 1 : 0;
  });
  for (std::size_t b = 0; b < nblocks; ++b) block_start[b + 1] = block_start[b] + block_kept[b];
  SubsampledPoints out;
  reserveHugePages(out.points, block_start[nblocks]);
  reserveHugePages(out.intensity, block_start[nblocks]);
  out.points.resize(block_start[nblocks]);
  out.intensity.assign(block_start[nblocks], 0.f);
  tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t b) {
    std::size_t k = block_start[b];
    for (std::size_t i = b * kBlock; i < std::min(n_in, (b + 1) * kBlock); ++i) {
      if (!valid(cloud.points[i]) || !kept(i)) continue;
      out.points[k] = cloud.points[i];
      if (has_i) out.intensity[k] = cloud.intensity[i];
      ++k;
    }
  });
  return out;
}

struct VoxelPlanes {
  std::vector<std::vector<VoxelPlane>> per_voxel;
  std::size_t voxels_fitted = 0;  // voxels with enough points for two planes
  std::size_t planes = 0;
};

// Step 3. Planes per voxel (only voxels that can hold two planes).
VoxelPlanes fitPlanes(const std::vector<Eigen::Vector3f>& pts, const VoxelGrid& grid, const DepthContinuousOptions& opt) {
  const std::size_t nvox = grid.size();
  const std::size_t min_pts = static_cast<std::size_t>(opt.plane.min_points);
  VoxelPlanes out;
  out.per_voxel.resize(nvox);
  tbb::enumerable_thread_specific<PlaneFitScratch> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nvox, 8), [&](const auto& r) {
    PlaneFitScratch& s = scratch.local();
    for (std::size_t vi = r.begin(); vi != r.end(); ++vi) {
      const std::size_t n = grid.count(vi);
      if (n < 2 * min_pts) continue;
      fitVoxelPlanes(pts.data(), grid.membersOf(vi), n, opt.plane, splitMix64(opt.seed ^ grid.keys[vi]),
                     out.per_voxel[vi], s);
    }
  });
  for (std::size_t vi = 0; vi < nvox; ++vi) {
    if (grid.count(vi) >= 2 * min_pts) ++out.voxels_fitted;
    out.planes += out.per_voxel[vi].size();
  }
  return out;
}

// Step 5. Where the grown boxes overlap, neighbouring voxels report the same edge: keep the first
// sample (voxel key order) and drop later ones within `radius` of a kept one.
std::vector<LidarEdgePoint> dropDuplicates(const std::vector<VoxelLineEdges>& voxels, double radius) {
  std::vector<LidarEdgePoint> kept;
  std::unordered_multimap<std::uint64_t, std::uint32_t> kept_cells;
  auto cellKey = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    return packVoxelKey(static_cast<std::int64_t>(std::floor(p.x() / radius)) + dx,
                        static_cast<std::int64_t>(std::floor(p.y() / radius)) + dy,
                        static_cast<std::int64_t>(std::floor(p.z() / radius)) + dz);
  };
  for (const auto& o : voxels)
    for (const auto& e : o.points) {
      bool dup = false;
      for (int dx = -1; dx <= 1 && !dup; ++dx)
        for (int dy = -1; dy <= 1 && !dup; ++dy)
          for (int dz = -1; dz <= 1 && !dup; ++dz) {
            const auto range = kept_cells.equal_range(cellKey(e.point, dx, dy, dz));
            for (auto it = range.first; it != range.second && !dup; ++it)
              dup = (kept[it->second].point - e.point).squaredNorm() < radius * radius;
          }
      if (dup) continue;
      kept_cells.emplace(cellKey(e.point, 0, 0, 0), static_cast<std::uint32_t>(kept.size()));
      kept.push_back(e);
    }
  return kept;
}

}  // namespace

DepthContinuousResult extractDepthContinuousEdges(const PointCloud& cloud,
                                                  const DepthContinuousOptions& opt,
                                                  double min_range, double max_range) {
  opt.check();
  DepthContinuousResult result;
  DepthContinuousStats& st = result.stats;
  const auto t0 = Clock::now();
  const SubsampledPoints pts = subsample(cloud, opt, min_range, max_range);
  st.points_used = pts.points.size();
  // Step 2 (voxel_grid.hpp).
  const VoxelGrid grid = buildVoxelGrid(pts.points, opt.voxel_size, opt.voxel_margin);
  st.voxels = grid.size();
  st.voxelize_s = since(t0);

  const auto t1 = Clock::now();
  const VoxelPlanes planes = fitPlanes(pts.points, grid, opt);
  st.voxels_fitted = planes.voxels_fitted;
  st.planes = planes.planes;
  st.planes_s = since(t1);

  // Step 4 (plane_pair_lines.hpp), then step 5.
  const auto t2 = Clock::now();
  const std::vector<VoxelLineEdges> lines = sampleLinesOfPlanePairs(pts.points, pts.intensity, grid, planes.per_voxel, opt);
  for (const auto& o : lines) {
    st.plane_pairs += o.pairs;
    st.pairs_curved += o.curved;
    st.pairs_edge_on += o.edge_on;
    st.pairs_unrefitted += o.unrefitted;
    st.samples_tested += o.tested;
  }
  result.points = dropDuplicates(lines, std::max(0.6 * opt.sample_step, 0.5 * opt.plane.thickness));
  st.samples_kept = result.points.size();
  st.edges_s = since(t2);
  return result;
}

}  // namespace mfcalib::calib
