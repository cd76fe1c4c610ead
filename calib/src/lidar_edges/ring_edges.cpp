// Edges along the rings of a spinning LiDAR (ring_edges.hpp).
#include "mfcalib/calib/lidar_edges/ring_edges.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "mfcalib/calib/lidar_edges/cross_ring_edges.hpp"
#include "mfcalib/calib/lidar_edges/cross_ring_paint.hpp"
#include "mfcalib/core/error.hpp"
#include "lidar_edges/ring_candidates.hpp"

namespace mfcalib::calib {

void RingEdgeOptions::check() const {
  const char* who = "RingEdgeOptions";
  if (max_gap_px < 0 || max_gap_px > 20) throw Error(who, "max_gap_px must be in [0, 20]");
  if (!(jump_min > 0.0) || !(jump_relative >= 0.0 && jump_relative < 1.0))
    throw Error(who, "need jump_min > 0 m and jump_relative in [0, 1)");
  if (continuity_points < 0 || continuity_points > 20) throw Error(who, "continuity_points must be in [0, 20]");
  if (!(smooth_min > 0.0) || !(smooth_relative >= 0.0)) throw Error(who, "need smooth_min > 0 m and smooth_relative >= 0");
  if (!(paint_min_step > 0.0) || !(paint_min_ratio >= 1.0))
    throw Error(who, "need paint_min_step > 0 and paint_min_ratio >= 1");
  if (paint_window < 1 || paint_window > 10) throw Error(who, "paint_window must be in [1, 10]");
  if (!(line_tolerance > 0.0) || !(line_tolerance_relative >= 0.0))
    throw Error(who, "need line_tolerance > 0 m and line_tolerance_relative >= 0");
  if (confirm_px < 0 || confirm_px > 50) throw Error(who, "confirm_px must be in [0, 50]");
  if (!(link_max_m > 0.0)) throw Error(who, "link_max_m must be > 0 m");
  if (min_chain < 1) throw Error(who, "min_chain must be >= 1");
  if (sky_gap_px <= max_gap_px || sky_gap_px > 1000)
    throw Error(who, "sky_gap_px must be above max_gap_px (a shorter run is a dropout) and at most 1000");
  if (!(sky_min_elevation_deg >= -90.0 && sky_min_elevation_deg <= 90.0))
    throw Error(who, "sky_min_elevation_deg must be in [-90, 90]");
  if (!(thin_min_elevation_deg >= -90.0 && thin_min_elevation_deg <= 90.0))
    throw Error(who, "thin_min_elevation_deg must be in [-90, 90]");
  if (cross_min_run < 2 || cross_min_run > 100) throw Error(who, "cross_min_run must be in [2, 100]");
  if (!(cross_max_spacing_deg > 0.0 && cross_max_spacing_deg <= 5.0))
    throw Error(who, "cross_max_spacing_deg must be in (0, 5] degrees");
  if (cross_stride < 1 || cross_stride > 50) throw Error(who, "cross_stride must be in [1, 50]");
  if (!(cross_surface_m > 0.0) || !(cross_surface_relative >= 0.0))
    throw Error(who, "need cross_surface_m > 0 m and cross_surface_relative >= 0");
  if (!(cross_paint_max_spacing_deg > 0.0 && cross_paint_max_spacing_deg <= 5.0))
    throw Error(who, "cross_paint_max_spacing_deg must be in (0, 5] degrees");
}

namespace {

// Links to the nearest candidate of the same kind and side on the adjacent rings: sets every
// candidate's up and down (-1: none).
void linkAdjacentRings(std::vector<std::vector<RingCandidate>>& rows, const RingEdgeOptions& o) {
  const int H = static_cast<int>(rows.size());
  auto link = [&](const RingCandidate& c, int r2) {
    int best = -1, best_dc = o.confirm_px + 1;
    for (int j = 0; j < static_cast<int>(rows[r2].size()); ++j) {
      const RingCandidate& d = rows[r2][j];
      const int dc = std::abs(d.col - c.col);
      if (d.kind != c.kind || d.side != c.side || dc >= best_dc) continue;
      if ((d.point - c.point).norm() > o.link_max_m) continue;
      best = j, best_dc = dc;
    }
    return best;
  };
  for (int r = 0; r < H; ++r)
    for (auto& c : rows[r]) {
      if (r > 0) c.up = link(c, r - 1);
      if (r + 1 < H) c.down = link(c, r + 1);
    }
}

struct Chains {
  std::vector<int> base;  // candidate j of row r is number base[r] + j
  std::vector<int> size;  // per candidate: the number of candidates in its chain
};

// Chains: union-find over the links (either direction).
Chains chainsOf(const std::vector<std::vector<RingCandidate>>& rows) {
  const int H = static_cast<int>(rows.size());
  Chains ch;
  ch.base.assign(H + 1, 0);
  for (int r = 0; r < H; ++r) ch.base[r + 1] = ch.base[r] + static_cast<int>(rows[r].size());
  const std::vector<int>& base = ch.base;
  std::vector<int> parent(base[H]);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (int r = 0; r < H; ++r)
    for (int j = 0; j < static_cast<int>(rows[r].size()); ++j) {
      const RingCandidate& c = rows[r][j];
      if (c.up >= 0) parent[find(base[r] + j)] = find(base[r - 1] + c.up);
      if (c.down >= 0) parent[find(base[r] + j)] = find(base[r + 1] + c.down);
    }
  std::vector<int> count(base[H], 0);
  for (int i = 0; i < base[H]; ++i) ++count[find(i)];
  ch.size.resize(base[H]);
  for (int i = 0; i < base[H]; ++i) ch.size[i] = count[find(i)];
  return ch;
}

// The edge point of a confirmed candidate; `a` and `b`: the linked points on the rows above and
// below (or the candidate's own), whose difference is the edge's tangent.
LidarEdgePoint edgePointOf(const RingCandidate& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  LidarEdgePoint e;
  e.point = c.point;
  e.range = c.point.norm();
  e.intensity = c.intensity;
  if ((b - a).norm() > 1e-6) e.direction = (b - a).normalized();
  const Eigen::Vector3d ray = c.point / e.range;
  if (c.kind == RingEdgeKind::kDepth) {
    e.type = EdgeType::kDepthDiscontinuous;
    // Outward: perpendicular to the ray and the edge, toward the background.
    Eigen::Vector3d out = e.direction.squaredNorm() > 0.5 ? ray.cross(e.direction) : c.across;
    out -= out.dot(ray) * ray;
    if (out.norm() < 1e-9) out = c.across;
    out.normalize();
    if (out.dot(c.across) < 0.0) out = -out;
    e.outward = out;
    e.fg_intensity = c.fg_intensity;
    e.bg_range = c.bg_range;
    e.bg_intensity = c.bg_intensity;
    e.bg_absent = c.sky;
  } else {
    e.type = EdgeType::kIntensity;
    if (e.direction.squaredNorm() > 0.5) {
      Eigen::Vector3d nrm = c.across.cross(e.direction);
      if (nrm.norm() > 1e-9) {
        nrm.normalize();
        e.normal = nrm.dot(ray) > 0.0 ? Eigen::Vector3d(-nrm) : nrm;
      }
    }
  }
  return e;
}

struct EdgesByKind {
  std::vector<LidarEdgePoint> depth, paint;  // each in row-major order
};

// The candidates in chains of at least min_chain, as edge points.
EdgesByKind confirmedEdges(const std::vector<std::vector<RingCandidate>>& rows, const Chains& chains, int min_chain) {
  EdgesByKind out;
  for (int r = 0; r < static_cast<int>(rows.size()); ++r)
    for (int j = 0; j < static_cast<int>(rows[r].size()); ++j) {
      const RingCandidate& c = rows[r][j];
      if (chains.size[chains.base[r] + j] < min_chain) continue;
      const Eigen::Vector3d a = c.up >= 0 ? rows[r - 1][c.up].point : c.point;
      const Eigen::Vector3d b = c.down >= 0 ? rows[r + 1][c.down].point : c.point;
      (c.kind == RingEdgeKind::kDepth ? out.depth : out.paint).push_back(edgePointOf(c, a, b));
    }
  return out;
}

// Across rings (cross_ring_edges.hpp, cross_ring_paint.hpp), on the rows' elevations.
EdgesByKind crossRingEdges(const SphericalImage& img, const RingEdgeOptions& o, float iscale, bool depth, bool paint) {
  EdgesByKind out;
  if (!depth && !paint) return out;
  const RingGrid grid{img, o, iscale};
  const std::vector<double> elevation = ringRowElevations(img);
  if (depth) out.depth = extractCrossRingEdges(grid, elevation);
  if (paint) out.paint = extractCrossRingPaint(grid, elevation);
  return out;
}

}  // namespace

std::vector<LidarEdgePoint> extractRingEdges(const SphericalImage& img, const RingEdgeOptions& o, bool depth,
                                             bool paint, RingEdgeStats* stats) {
  o.check();
  if (img.grid != ImageGrid::kRing) throw Error("RingEdgeOptions", "ring edges need a ring-grid image");
  float imax = 0.f;
  for (float v : img.intensity) imax = std::max(imax, v);
  const float iscale = imax <= 1.0f ? 255.f : 1.f;  // normalised intensities -> 0..255

  std::vector<std::vector<RingCandidate>> rows(img.height);
  for (int r = 0; r < img.height; ++r) rows[r] = ringCandidates(img, o, iscale, r, depth, paint);
  RingEdgeStats st;
  for (const auto& row : rows)
    for (const auto& c : row) {
      ++(c.kind == RingEdgeKind::kDepth ? st.depth_candidates : st.paint_candidates);
      st.depth_dropout_candidates += c.dropout;
    }

  linkAdjacentRings(rows, o);
  EdgesByKind edges = confirmedEdges(rows, chainsOf(rows), o.min_chain);
  const EdgesByKind cross = crossRingEdges(img, o, iscale, depth && o.cross_edges, paint && o.cross_paint);
  edges.depth.insert(edges.depth.end(), cross.depth.begin(), cross.depth.end());
  edges.paint.insert(edges.paint.end(), cross.paint.begin(), cross.paint.end());
  st.depth_points = edges.depth.size();
  st.paint_points = edges.paint.size();
  if (stats) *stats = st;
  edges.depth.insert(edges.depth.end(), edges.paint.begin(), edges.paint.end());
  return edges.depth;
}

}  // namespace mfcalib::calib
