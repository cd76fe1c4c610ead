// Lines of plane pairs inside each voxel, for the depth-continuous edges (plane_pair_lines.hpp).
#include "lidar_edges/plane_pair_lines.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>

namespace mfcalib::calib {

namespace {

struct Support {
  float t;          // position along the line (m)
  float intensity;
  bool operator<(const Support& o) const { return t < o.t; }
};

struct Scratch {
  std::vector<Support> si, sj;
  std::vector<double> prefix_i, prefix_j;
  std::vector<std::uint8_t> keep;
  std::vector<std::uint32_t> refit_a, refit_b;  // points of each plane of a pair, away from their line
  FlatnessScratch flat;
  std::vector<double> reach;  // apparentWidth (voxel_planes.hpp): distances across the line
};

// The points of one voxel.
struct VoxelPoints {
  const Eigen::Vector3f* points;  // the whole subsampled cloud
  const float* intensity;
  const std::uint32_t* idx;       // this voxel's members
  std::size_t n;
};

struct Line {
  Eigen::Vector3d dir;  // unit, canonical sign
  Eigen::Vector3d x0;   // the line's point nearest the origin
};

struct Span {
  double tmin, tmax;  // along the line from x0 (m)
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

Line intersectionLine(const VoxelPlane& pa, const VoxelPlane& pb) {
  Line l;
  l.dir = pa.normal.cross(pb.normal).normalized();
  int big = 0;
  l.dir.cwiseAbs().maxCoeff(&big);
  if (l.dir(big) < 0) l.dir = -l.dir;  // canonical sign: same line, same direction
  Eigen::Matrix3d A;
  A << pa.normal.transpose(), pb.normal.transpose(), l.dir.transpose();
  l.x0 = A.inverse() * Eigen::Vector3d(pa.offset, pb.offset, 0.0);
  return l;
}

// Near the line a divergent beam's footprint covers both planes and its echo mixes them, pulling
// those points off either plane (by ~0.5 px in the image on a 30 s Avia capture, measured with
// bench_edge_bias): refit each plane without that band. The footprint stretches by
// 1 / cos(incidence) on each plane: a floor seen at grazing incidence is mixed with the wall it
// meets over tens of centimetres. No line when either plane has too few points beyond the band or
// the refitted planes no longer meet within the angle range: then every point of that plane may be
// a mixed one (DepthContinuousOptions::drop_unrefitted says what the caller does with the pair).
std::optional<Line> refitAwayFromLine(const VoxelPoints& vp, const VoxelPlane& pa, const VoxelPlane& pb,
                                      const Line& line, const DepthContinuousOptions& opt, double cos_min,
                                      double cos_max, Scratch& s) {
  const Eigen::Vector3d& dir = line.dir;
  const Eigen::Vector3d& x0 = line.x0;
  const double thick = opt.plane.thickness;
  const Eigen::Vector3d ray0 = x0.normalized();
  const double base = std::max(opt.refit_margin, opt.refit_margin_relative * x0.norm());
  const double margin_a = base / std::max(0.1, std::abs(pa.normal.dot(ray0)));
  const double margin_b = base / std::max(0.1, std::abs(pb.normal.dot(ray0)));
  VoxelPlane ra = pa, rb = pb;
  s.refit_a.clear();
  s.refit_b.clear();
  for (std::size_t m = 0; m < vp.n; ++m) {
    const Eigen::Vector3d p = vp.points[vp.idx[m]].cast<double>();
    const double t = dir.dot(p - x0);
    const double d2 = (p - x0 - t * dir).squaredNorm();
    if (std::abs(pa.normal.dot(p) - pa.offset) <= thick) {
      if (d2 >= margin_a * margin_a) s.refit_a.push_back(vp.idx[m]);
    } else if (std::abs(pb.normal.dot(p) - pb.offset) <= thick) {
      if (d2 >= margin_b * margin_b) s.refit_b.push_back(vp.idx[m]);
    }
  }
  const std::size_t need = static_cast<std::size_t>(std::max(10, opt.plane.min_points / 2));
  if (s.refit_a.size() >= need && s.refit_b.size() >= need &&
      fitPlanePca(vp.points, s.refit_a.data(), s.refit_a.size(), ra) &&
      fitPlanePca(vp.points, s.refit_b.data(), s.refit_b.size(), rb)) {
    // Keep the sensor-facing orientation of the original fit.
    if (ra.normal.dot(pa.normal) < 0) { ra.normal = -ra.normal; ra.offset = -ra.offset; }
    if (rb.normal.dot(pb.normal) < 0) { rb.normal = -rb.normal; rb.offset = -rb.offset; }
    const double c2 = ra.normal.dot(rb.normal);
    if (c2 <= cos_min && c2 >= cos_max) return intersectionLine(ra, rb);
  }
  return std::nullopt;
}

// Both planes must be seen flat. A plane too narrow to judge is dropped with its pair: narrow
// slivers are what a pole fits as (with them allowed, measured on the street scene, 0.15 deg /
// 2.5 cm of bias remained); the cost is narrow real faces (a kerb).
bool bothFlat(const VoxelPoints& vp, const std::vector<VoxelPlane>& pl, std::size_t a, std::size_t b,
              const Line& line, const DepthContinuousOptions& opt, Scratch& s) {
  const double margin = std::max(opt.refit_margin, opt.refit_margin_relative * line.x0.norm());
  const double thick = opt.plane.thickness;
  return flatAcrossLine(vp.points, vp.idx, vp.n, pl, a, line.x0, line.dir, thick, margin, opt.flatness, s.flat) == Flatness::kFlat &&
         flatAcrossLine(vp.points, vp.idx, vp.n, pl, b, line.x0, line.dir, thick, margin, opt.flatness, s.flat) == Flatness::kFlat;
}

// Both faces must span enough of the view (see apparentWidth), measured from the line's point
// nearest the voxel's centre.
bool bothWideEnough(const VoxelPoints& vp, const VoxelPlane& pa, const VoxelPlane& pb, const Line& line,
                    const Eigen::Vector3d& centre, const DepthContinuousOptions& opt, Scratch& s) {
  const Eigen::Vector3d xc = line.x0 + line.dir * line.dir.dot(centre - line.x0);
  const double min_w = opt.min_apparent_width_deg * M_PI / 180.0;
  const double thick = opt.plane.thickness;
  if (apparentWidth(vp.points, vp.idx, vp.n, pa, pb, xc, line.dir, thick, s.reach) < min_w ||
      apparentWidth(vp.points, vp.idx, vp.n, pb, pa, xc, line.dir, thick, s.reach) < min_w)
    return false;
  return true;
}

// Clip to the voxel's box (corner lo, side v) grown by `tau` (slabs): an edge on a voxel face is
// fitted slightly differently by each voxel around it, and each might place it just outside its own
// box; the overlap is removed afterwards (dropDuplicates, depth_continuous_edges.cpp).
std::optional<Span> clipToGrownVoxel(const Line& line, const Eigen::Vector3d& lo, double v, double tau) {
  const Eigen::Vector3d& dir = line.dir;
  const Eigen::Vector3d& x0 = line.x0;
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
  if (!inside || !(tmin < tmax)) return std::nullopt;
  return Span{tmin, tmax};
}

// Support points (into s.si, s.sj, sorted along the line, with their intensities' prefix sums): on
// one plane, off the other by more than the thickness (so that the band near the line, where a point
// may belong to either, does not count), and within support_radius beyond that band. False when a
// plane has fewer than min_support_points. `c`: the cosine between the two planes' normals.
bool gatherSupports(const VoxelPoints& vp, const VoxelPlane& pa, const VoxelPlane& pb, double c, const Line& line,
                    const DepthContinuousOptions& opt, Scratch& s) {
  const Eigen::Vector3d& dir = line.dir;
  const Eigen::Vector3d& x0 = line.x0;
  const double thick = opt.plane.thickness;
  const double sin_angle = std::sqrt(std::max(1e-12, 1.0 - c * c));
  const double r_perp = opt.support_radius + thick / sin_angle;
  s.si.clear();
  s.sj.clear();
  for (std::size_t m = 0; m < vp.n; ++m) {
    const Eigen::Vector3d p = vp.points[vp.idx[m]].cast<double>();
    const double da = pa.normal.dot(p) - pa.offset;
    const double db = pb.normal.dot(p) - pb.offset;
    const double t = dir.dot(p - x0);
    if ((p - x0 - t * dir).squaredNorm() > r_perp * r_perp) continue;
    const Support sup{static_cast<float>(t), vp.intensity[vp.idx[m]]};
    if (std::abs(da) <= thick && std::abs(db) > thick) s.si.push_back(sup);
    else if (std::abs(db) <= thick && std::abs(da) > thick) s.sj.push_back(sup);
  }
  if (s.si.size() < static_cast<std::size_t>(opt.min_support_points) ||
      s.sj.size() < static_cast<std::size_t>(opt.min_support_points))
    return false;
  std::sort(s.si.begin(), s.si.end());
  std::sort(s.sj.begin(), s.sj.end());
  prefixSums(s.si, s.prefix_i);
  prefixSums(s.sj, s.prefix_j);
  return true;
}

// Drop short runs of kept samples (specks), unless they reach the clip ends (they may go on next door).
void appendLongRuns(const std::vector<std::uint8_t>& keep, const std::vector<LidarEdgePoint>& cand, double step,
                    double min_length, std::vector<LidarEdgePoint>& out) {
  const std::size_t ns = keep.size();
  std::size_t q = 0;
  while (q < ns) {
    if (!keep[q]) { ++q; continue; }
    std::size_t e = q;
    while (e + 1 < ns && keep[e + 1]) ++e;
    const double len = static_cast<double>(e - q) * step;
    const bool at_end = q == 0 || e + 1 == ns;
    if (len + 1e-9 >= min_length || at_end)
      for (std::size_t u = q; u <= e; ++u) out.push_back(cand[u]);
    q = e + 1;
  }
}

// Samples on a grid of the line's own parameter (t from the point nearest the origin), so that
// neighbouring voxels continue the same spacing; a sample is kept where both planes have
// min_support_points supports within half a window of it.
void sampleSupportedLine(const VoxelPlane& pa, const VoxelPlane& pb, const Line& line, const Span& span,
                         const DepthContinuousOptions& opt, Scratch& s, VoxelLineEdges& out) {
  const Eigen::Vector3d& dir = line.dir;
  const Eigen::Vector3d& x0 = line.x0;
  const double step = opt.sample_step;
  const float half_window = static_cast<float>(std::max(step, 0.5 * opt.support_radius));
  const double x0t = dir.dot(x0);  // ~0 by construction
  const auto k0 = static_cast<long>(std::ceil((span.tmin + x0t) / step));
  const auto k1 = static_cast<long>(std::floor((span.tmax + x0t) / step));
  if (k1 < k0) return;
  const std::size_t ns = static_cast<std::size_t>(k1 - k0 + 1);
  s.keep.assign(ns, 0);
  std::vector<LidarEdgePoint> cand(ns);
  for (std::size_t q = 0; q < ns; ++q) {
    const double t = static_cast<double>(k0 + static_cast<long>(q)) * step - x0t;
    const Eigen::Vector3d sp = x0 + t * dir;
    ++out.tested;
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
    e.normal = std::abs(pa.normal.dot(ray)) >= std::abs(pb.normal.dot(ray)) ? pa.normal : pb.normal;
    e.intensity = (wa.second + wb.second) / double(wa.first + wb.first);
  }
  appendLongRuns(s.keep, cand, step, opt.min_segment_length, out.points);
}

// Every pair of the voxel's planes (corner lo) within the angle range: its line, refitted, tested,
// clipped, supported and sampled.
void edgesOfVoxel(const VoxelPoints& vp, const std::vector<VoxelPlane>& pl, const Eigen::Vector3d& lo,
                  const DepthContinuousOptions& opt, Scratch& s, VoxelLineEdges& out) {
  const double cos_min = std::cos(opt.min_angle_deg * M_PI / 180.0);
  const double cos_max = std::cos(opt.max_angle_deg * M_PI / 180.0);
  const double v = opt.voxel_size;
  const double tau = 0.5 * opt.voxel_margin;
  for (std::size_t a = 0; a < pl.size(); ++a)
    for (std::size_t b = a + 1; b < pl.size(); ++b) {
      const double c = pl[a].normal.dot(pl[b].normal);
      if (c > cos_min || c < cos_max) continue;
      ++out.pairs;
      Line line = intersectionLine(pl[a], pl[b]);
      if (opt.refit_margin > 0.0) {
        if (const std::optional<Line> r = refitAwayFromLine(vp, pl[a], pl[b], line, opt, cos_min, cos_max, s)) {
          line = *r;
        } else {
          ++out.unrefitted;
          if (opt.drop_unrefitted) continue;
        }
      }
      if (opt.flat_test && !bothFlat(vp, pl, a, b, line, opt, s)) {
        ++out.curved;
        continue;
      }
      if (opt.min_apparent_width_deg > 0.0 &&
          !bothWideEnough(vp, pl[a], pl[b], line, lo + Eigen::Vector3d::Constant(0.5 * v), opt, s)) {
        ++out.edge_on;
        continue;
      }
      const std::optional<Span> span = clipToGrownVoxel(line, lo, v, tau);
      if (!span || !gatherSupports(vp, pl[a], pl[b], c, line, opt, s)) continue;
      sampleSupportedLine(pl[a], pl[b], line, *span, opt, s, out);
    }
}

}  // namespace

std::vector<VoxelLineEdges> sampleLinesOfPlanePairs(const std::vector<Eigen::Vector3f>& points,
                                                    const std::vector<float>& intensity, const VoxelGrid& grid,
                                                    const std::vector<std::vector<VoxelPlane>>& planes,
                                                    const DepthContinuousOptions& opt) {
  const std::size_t nvox = grid.size();
  std::vector<VoxelLineEdges> out(nvox);
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nvox, 8), [&](const auto& r) {
    Scratch& s = scratch.local();
    for (std::size_t vi = r.begin(); vi != r.end(); ++vi) {
      if (planes[vi].size() < 2) continue;
      const Eigen::Vector3i cell = unpackVoxelKey(grid.keys[vi]);
      const Eigen::Vector3d lo = cell.cast<double>() * opt.voxel_size;
      const VoxelPoints vp{points.data(), intensity.data(), grid.membersOf(vi), grid.count(vi)};
      edgesOfVoxel(vp, planes[vi], lo, opt, s, out[vi]);
    }
  });
  return out;
}

}  // namespace mfcalib::calib
