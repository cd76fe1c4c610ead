// Depth-continuous edges from plane pairs in voxels (depth_continuous_edges.hpp).
#include "mfcalib/calib/lidar_edges/depth_continuous_edges.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "mfcalib/core/error.hpp"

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

// 21 bits per axis, offset so that negative voxel coordinates pack too (+-1e6 voxels).
constexpr std::int64_t kKeyOffset = 1 << 20;
constexpr std::int64_t kKeyLimit = (1 << 20) - 2;
std::uint64_t packKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kKeyOffset) << 42) |
         (static_cast<std::uint64_t>(y + kKeyOffset) << 21) |
         static_cast<std::uint64_t>(z + kKeyOffset);
}
Eigen::Vector3i unpackKey(std::uint64_t k) {
  const auto m = (std::uint64_t{1} << 21) - 1;
  return {static_cast<int>(static_cast<std::int64_t>((k >> 42) & m) - kKeyOffset),
          static_cast<int>(static_cast<std::int64_t>((k >> 21) & m) - kKeyOffset),
          static_cast<int>(static_cast<std::int64_t>(k & m) - kKeyOffset)};
}

struct Membership {
  std::uint64_t key;
  std::uint32_t point;  // index into the compact point array
  bool operator<(const Membership& o) const {
    return key != o.key ? key < o.key : point < o.point;
  }
};

struct Support {
  float t;          // position along the line (m)
  float intensity;
  bool operator<(const Support& o) const { return t < o.t; }
};

struct Scratch {
  PlaneFitScratch fit;
  std::vector<Support> si, sj;
  std::vector<double> prefix_i, prefix_j;
  std::vector<std::uint8_t> keep;
  std::vector<std::uint32_t> refit_a, refit_b;  // points of each plane of a pair, away from their line
  FlatnessScratch flat;
  std::vector<double> reach;  // apparentWidth (voxel_planes.hpp): distances across the line
};

// Number of supports with t in [lo, hi] and the sum of their intensities.
std::pair<int, double> window(const std::vector<Support>& s, const std::vector<double>& prefix,
                              float lo, float hi) {
  const auto a = std::lower_bound(s.begin(), s.end(), Support{lo, 0.f}) - s.begin();
  const auto b = std::upper_bound(s.begin(), s.end(), Support{hi, 0.f}) - s.begin();
  return {static_cast<int>(b - a), prefix[static_cast<std::size_t>(b)] - prefix[static_cast<std::size_t>(a)]};
}

void prefixSums(const std::vector<Support>& s, std::vector<double>& prefix) {
  prefix.resize(s.size() + 1);
  prefix[0] = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k) prefix[k + 1] = prefix[k] + s[k].intensity;
}

}  // namespace

DepthContinuousResult extractDepthContinuousEdges(const PointCloud& cloud,
                                                  const DepthContinuousOptions& opt,
                                                  double min_range, double max_range) {
  opt.check();
  DepthContinuousResult result;
  DepthContinuousStats& st = result.stats;
  const auto t0 = Clock::now();
  const bool has_i = cloud.hasIntensity();
  const double v = opt.voxel_size;

  // 1. Range filter and pseudo-random subsampling: keep point i when hash(seed, i) falls under
  //    the quota (a stride would alias with the Livox's interleaved laser channels).
  const double rmin2 = min_range * min_range;
  const double rmax2 = max_range > 0.0 ? max_range * max_range : INFINITY;
  auto valid = [&](const Eigen::Vector3f& p) {
    if (!p.allFinite()) return false;
    const double r2 = p.cast<double>().squaredNorm();
    return r2 >= rmin2 && r2 <= rmax2 &&
           std::abs(p.x()) < kKeyLimit * v && std::abs(p.y()) < kKeyLimit * v &&
           std::abs(p.z()) < kKeyLimit * v;
  };
  // Fixed blocks (not threads) so that the selection and its order never depend on scheduling.
  const std::size_t n_in = cloud.points.size();
  constexpr std::size_t kBlock = 1 << 16;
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
  std::vector<Eigen::Vector3f> pts(block_start[nblocks]);
  std::vector<float> inten(block_start[nblocks], 0.f);
  tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t b) {
    std::size_t k = block_start[b];
    for (std::size_t i = b * kBlock; i < std::min(n_in, (b + 1) * kBlock); ++i) {
      if (!valid(cloud.points[i]) || !kept(i)) continue;
      pts[k] = cloud.points[i];
      if (has_i) inten[k] = cloud.intensity[i];
      ++k;
    }
  });
  st.points_used = pts.size();

  // 2. Voxel memberships (a point near a face also belongs to the neighbour), sorted by key.
  const double margin = opt.voxel_margin;
  auto memberships = [&](std::uint32_t k, auto&& emit) {
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double x = pts[k][a];
      const auto c = static_cast<std::int64_t>(std::floor(x / v));
      const double f = x - static_cast<double>(c) * v;  // in [0, v)
      lo[a] = f < margin ? c - 1 : c;
      hi[a] = v - f <= margin ? c + 1 : c;
    }
    for (auto x = lo[0]; x <= hi[0]; ++x)
      for (auto y = lo[1]; y <= hi[1]; ++y)
        for (auto z = lo[2]; z <= hi[2]; ++z) emit(packKey(x, y, z));
  };
  const std::size_t np = pts.size(), mblocks = (np + kBlock - 1) / kBlock;
  std::vector<std::size_t> mstart(mblocks + 1, 0);
  tbb::parallel_for(std::size_t{0}, mblocks, [&](std::size_t b) {
    std::size_t c = 0;
    for (std::size_t k = b * kBlock; k < std::min(np, (b + 1) * kBlock); ++k)
      memberships(static_cast<std::uint32_t>(k), [&](std::uint64_t) { ++c; });
    mstart[b + 1] = c;
  });
  for (std::size_t b = 0; b < mblocks; ++b) mstart[b + 1] += mstart[b];
  std::vector<Membership> memb(mstart[mblocks]);
  tbb::parallel_for(std::size_t{0}, mblocks, [&](std::size_t b) {
    std::size_t m = mstart[b];
    for (std::size_t k = b * kBlock; k < std::min(np, (b + 1) * kBlock); ++k)
      memberships(static_cast<std::uint32_t>(k), [&](std::uint64_t key) {
        memb[m++] = {key, static_cast<std::uint32_t>(k)};
      });
  });
  tbb::parallel_sort(memb.begin(), memb.end());
  std::vector<std::uint32_t> member_idx(memb.size());
  std::vector<std::size_t> begin;  // run starts, plus the end
  std::vector<std::uint64_t> keys;
  for (std::size_t m = 0; m < memb.size(); ++m) {
    member_idx[m] = memb[m].point;
    if (m == 0 || memb[m].key != memb[m - 1].key) {
      begin.push_back(m);
      keys.push_back(memb[m].key);
    }
  }
  begin.push_back(memb.size());
  memb.clear();
  memb.shrink_to_fit();
  const std::size_t nvox = keys.size();
  st.voxels = nvox;
  st.voxelize_s = since(t0);

  // 3. Planes per voxel (only voxels that can hold two planes).
  const auto t1 = Clock::now();
  const std::size_t min_pts = static_cast<std::size_t>(opt.plane.min_points);
  std::vector<std::vector<VoxelPlane>> planes(nvox);
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nvox, 8), [&](const auto& r) {
    Scratch& s = scratch.local();
    for (std::size_t vi = r.begin(); vi != r.end(); ++vi) {
      const std::size_t n = begin[vi + 1] - begin[vi];
      if (n < 2 * min_pts) continue;
      fitVoxelPlanes(pts.data(), member_idx.data() + begin[vi], n, opt.plane,
                     splitMix64(opt.seed ^ keys[vi]), planes[vi], s.fit);
    }
  });
  for (std::size_t vi = 0; vi < nvox; ++vi) {
    if (begin[vi + 1] - begin[vi] >= 2 * min_pts) ++st.voxels_fitted;
    st.planes += planes[vi].size();
  }
  st.planes_s = since(t1);

  // 4. Lines of plane pairs, sampled inside the voxel, kept where both planes support them.
  const auto t2 = Clock::now();
  struct VoxelOut {
    std::vector<LidarEdgePoint> pts;
    std::size_t pairs = 0, tested = 0, curved = 0, edge_on = 0;
  };
  std::vector<VoxelOut> out(nvox);
  const double cos_min = std::cos(opt.min_angle_deg * M_PI / 180.0);
  const double cos_max = std::cos(opt.max_angle_deg * M_PI / 180.0);
  const double thick = opt.plane.thickness;
  const double step = opt.sample_step;
  const float half_window = static_cast<float>(std::max(step, 0.5 * opt.support_radius));
  const double tau = 0.5 * opt.voxel_margin;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nvox, 8), [&](const auto& r) {
    Scratch& s = scratch.local();
    for (std::size_t vi = r.begin(); vi != r.end(); ++vi) {
      const auto& pl = planes[vi];
      if (pl.size() < 2) continue;
      const Eigen::Vector3i cell = unpackKey(keys[vi]);
      const Eigen::Vector3d lo = cell.cast<double>() * v;
      const std::uint32_t* idx = member_idx.data() + begin[vi];
      const std::size_t n = begin[vi + 1] - begin[vi];
      for (std::size_t a = 0; a < pl.size(); ++a)
        for (std::size_t b = a + 1; b < pl.size(); ++b) {
          const double c = pl[a].normal.dot(pl[b].normal);
          if (c > cos_min || c < cos_max) continue;
          ++out[vi].pairs;
          const auto line = [](const VoxelPlane& pa, const VoxelPlane& pb, Eigen::Vector3d* d, Eigen::Vector3d* x) {
            *d = pa.normal.cross(pb.normal).normalized();
            int big = 0;
            d->cwiseAbs().maxCoeff(&big);
            if ((*d)(big) < 0) *d = -*d;  // canonical sign: same line, same direction
            Eigen::Matrix3d A;
            A << pa.normal.transpose(), pb.normal.transpose(), d->transpose();
            *x = A.inverse() * Eigen::Vector3d(pa.offset, pb.offset, 0.0);
          };
          Eigen::Vector3d dir, x0;
          line(pl[a], pl[b], &dir, &x0);
          if (opt.refit_margin > 0.0) {
            // Near the line a divergent beam's footprint covers both planes and its echo mixes
            // them, pulling those points off either plane (by ~0.5 px in the image on a 30 s Avia
            // capture, measured with bench_edge_bias): refit each plane without that band.
            // The footprint stretches by 1 / cos(incidence) on each plane: a floor seen at grazing
            // incidence is mixed with the wall it meets over tens of centimetres.
            const Eigen::Vector3d ray0 = x0.normalized();
            const double base = std::max(opt.refit_margin, opt.refit_margin_relative * x0.norm());
            const double margin_a = base / std::max(0.1, std::abs(pl[a].normal.dot(ray0)));
            const double margin_b = base / std::max(0.1, std::abs(pl[b].normal.dot(ray0)));
            VoxelPlane ra = pl[a], rb = pl[b];
            s.refit_a.clear();
            s.refit_b.clear();
            for (std::size_t m = 0; m < n; ++m) {
              const Eigen::Vector3d p = pts[idx[m]].cast<double>();
              const double t = dir.dot(p - x0);
              const double d2 = (p - x0 - t * dir).squaredNorm();
              if (std::abs(pl[a].normal.dot(p) - pl[a].offset) <= thick) {
                if (d2 >= margin_a * margin_a) s.refit_a.push_back(idx[m]);
              } else if (std::abs(pl[b].normal.dot(p) - pl[b].offset) <= thick) {
                if (d2 >= margin_b * margin_b) s.refit_b.push_back(idx[m]);
              }
            }
            const std::size_t need = static_cast<std::size_t>(std::max(10, opt.plane.min_points / 2));
            if (s.refit_a.size() >= need && s.refit_b.size() >= need &&
                fitPlanePca(pts.data(), s.refit_a.data(), s.refit_a.size(), ra) &&
                fitPlanePca(pts.data(), s.refit_b.data(), s.refit_b.size(), rb)) {
              // Keep the sensor-facing orientation of the original fit.
              if (ra.normal.dot(pl[a].normal) < 0) { ra.normal = -ra.normal; ra.offset = -ra.offset; }
              if (rb.normal.dot(pl[b].normal) < 0) { rb.normal = -rb.normal; rb.offset = -rb.offset; }
              const double c2 = ra.normal.dot(rb.normal);
              if (c2 <= cos_min && c2 >= cos_max) line(ra, rb, &dir, &x0);
            }
          }
          if (opt.flat_test) {
            const double margin = std::max(opt.refit_margin, opt.refit_margin_relative * x0.norm());
            // Both planes must be seen flat. A plane too narrow to judge is dropped with its pair:
            // narrow slivers are what a pole fits as (with them allowed, measured on the street
            // scene, 0.15 deg / 2.5 cm of bias remained); the cost is narrow real faces (a kerb).
            if (flatAcrossLine(pts.data(), idx, n, pl, a, x0, dir, thick, margin, opt.flatness, s.flat) != Flatness::kFlat ||
                flatAcrossLine(pts.data(), idx, n, pl, b, x0, dir, thick, margin, opt.flatness, s.flat) != Flatness::kFlat) {
              ++out[vi].curved;
              continue;
            }
          }
          if (opt.min_apparent_width_deg > 0.0) {
            // Both faces must span enough of the view (see apparentWidth), measured from the
            // line's point nearest the voxel's centre.
            const Eigen::Vector3d centre = lo + Eigen::Vector3d::Constant(0.5 * v);
            const Eigen::Vector3d xc = x0 + dir * dir.dot(centre - x0);
            const double min_w = opt.min_apparent_width_deg * M_PI / 180.0;
            if (apparentWidth(pts.data(), idx, n, pl[a], pl[b], xc, dir, thick, s.reach) < min_w ||
                apparentWidth(pts.data(), idx, n, pl[b], pl[a], xc, dir, thick, s.reach) < min_w) {
              ++out[vi].edge_on;
              continue;
            }
          }
          // Clip to the voxel's box grown by `tau` (slabs): an edge on a voxel face is fitted
          // slightly differently by each voxel around it, and each might place it just outside
          // its own box; the overlap is removed afterwards (dedupe below).
          double tmin = -INFINITY, tmax = INFINITY;
          bool inside = true;
          for (int k = 0; k < 3 && inside; ++k) {
            if (std::abs(dir(k)) < 1e-12) {
              inside = x0(k) >= lo(k) - tau && x0(k) < lo(k) + v + tau;
            } else {
              double ta = (lo(k) - tau - x0(k)) / dir(k), tb = (lo(k) + v + tau - x0(k)) / dir(k);
              if (ta > tb) std::swap(ta, tb);
              tmin = std::max(tmin, ta);
              tmax = std::min(tmax, tb);
            }
          }
          if (!inside || !(tmin < tmax)) continue;
          // Support points: on one plane, off the other by more than the thickness (so that the
          // band near the line, where a point may belong to either, does not count), and within
          // support_radius beyond that band.
          const double sin_angle = std::sqrt(std::max(1e-12, 1.0 - c * c));
          const double r_perp = opt.support_radius + thick / sin_angle;
          s.si.clear();
          s.sj.clear();
          for (std::size_t m = 0; m < n; ++m) {
            const Eigen::Vector3d p = pts[idx[m]].cast<double>();
            const double da = pl[a].normal.dot(p) - pl[a].offset;
            const double db = pl[b].normal.dot(p) - pl[b].offset;
            const double t = dir.dot(p - x0);
            if ((p - x0 - t * dir).squaredNorm() > r_perp * r_perp) continue;
            const Support sup{static_cast<float>(t), inten[idx[m]]};
            if (std::abs(da) <= thick && std::abs(db) > thick) s.si.push_back(sup);
            else if (std::abs(db) <= thick && std::abs(da) > thick) s.sj.push_back(sup);
          }
          if (s.si.size() < static_cast<std::size_t>(opt.min_support_points) ||
              s.sj.size() < static_cast<std::size_t>(opt.min_support_points))
            continue;
          std::sort(s.si.begin(), s.si.end());
          std::sort(s.sj.begin(), s.sj.end());
          prefixSums(s.si, s.prefix_i);
          prefixSums(s.sj, s.prefix_j);
          // Samples on a grid of the line's own parameter (t from the point nearest the origin),
          // so that neighbouring voxels continue the same spacing.
          const double x0t = dir.dot(x0);  // ~0 by construction
          const auto k0 = static_cast<long>(std::ceil((tmin + x0t) / step));
          const auto k1 = static_cast<long>(std::floor((tmax + x0t) / step));
          if (k1 < k0) continue;
          const std::size_t ns = static_cast<std::size_t>(k1 - k0 + 1);
          s.keep.assign(ns, 0);
          std::vector<LidarEdgePoint> cand(ns);
          for (std::size_t q = 0; q < ns; ++q) {
            const double t = static_cast<double>(k0 + static_cast<long>(q)) * step - x0t;
            const Eigen::Vector3d sp = x0 + t * dir;
            ++out[vi].tested;
            const float tf = static_cast<float>(t);
            const auto wa = window(s.si, s.prefix_i, tf - half_window, tf + half_window);
            const auto wb = window(s.sj, s.prefix_j, tf - half_window, tf + half_window);
            if (wa.first < opt.min_support_points || wb.first < opt.min_support_points) continue;
            s.keep[q] = 1;
            LidarEdgePoint& e = cand[q];
            e.point = sp;
            e.type = EdgeType::kDepthContinuous;
            e.direction = dir;
            e.range = sp.norm();
            const Eigen::Vector3d ray = sp / std::max(e.range, 1e-9);
            e.normal = std::abs(pl[a].normal.dot(ray)) >= std::abs(pl[b].normal.dot(ray))
                           ? pl[a].normal
                           : pl[b].normal;
            e.intensity = (wa.second + wb.second) / double(wa.first + wb.first);
          }
          // Drop short runs (specks), unless they reach the clip ends (they may go on next door).
          std::size_t q = 0;
          while (q < ns) {
            if (!s.keep[q]) { ++q; continue; }
            std::size_t e = q;
            while (e + 1 < ns && s.keep[e + 1]) ++e;
            const double len = static_cast<double>(e - q) * step;
            const bool at_end = q == 0 || e + 1 == ns;
            if (len + 1e-9 >= opt.min_segment_length || at_end)
              for (std::size_t u = q; u <= e; ++u) out[vi].pts.push_back(cand[u]);
            q = e + 1;
          }
        }
    }
  });
  // 5. Where the grown boxes overlap, neighbouring voxels report the same edge: keep the first
  //    sample (voxel key order) and drop later ones within `dedupe` of a kept one.
  const double dedupe = std::max(0.6 * step, 0.5 * thick);
  std::unordered_multimap<std::uint64_t, std::uint32_t> kept_cells;
  auto cellKey = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    return packKey(static_cast<std::int64_t>(std::floor(p.x() / dedupe)) + dx,
                   static_cast<std::int64_t>(std::floor(p.y() / dedupe)) + dy,
                   static_cast<std::int64_t>(std::floor(p.z() / dedupe)) + dz);
  };
  for (auto& o : out) {
    st.plane_pairs += o.pairs;
    st.pairs_curved += o.curved;
    st.pairs_edge_on += o.edge_on;
    st.samples_tested += o.tested;
    for (const auto& e : o.pts) {
      bool dup = false;
      for (int dx = -1; dx <= 1 && !dup; ++dx)
        for (int dy = -1; dy <= 1 && !dup; ++dy)
          for (int dz = -1; dz <= 1 && !dup; ++dz) {
            const auto range = kept_cells.equal_range(cellKey(e.point, dx, dy, dz));
            for (auto it = range.first; it != range.second && !dup; ++it)
              dup = (result.points[it->second].point - e.point).squaredNorm() < dedupe * dedupe;
          }
      if (dup) continue;
      kept_cells.emplace(cellKey(e.point, 0, 0, 0), static_cast<std::uint32_t>(result.points.size()));
      result.points.push_back(e);
    }
  }
  st.samples_kept = result.points.size();
  st.edges_s = since(t2);
  return result;
}

}  // namespace mfcalib::calib
