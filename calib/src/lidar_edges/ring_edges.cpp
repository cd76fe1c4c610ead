// Edges along the rings of a spinning LiDAR (ring_edges.hpp).
#include "mfcalib/calib/lidar_edges/ring_edges.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "mfcalib/calib/lidar_edges/cross_ring_paint.hpp"
#include "mfcalib/core/error.hpp"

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

enum Kind : int { kDepth = 0, kPaint = 1 };

struct Candidate {
  int col = 0;
  Kind kind = kDepth;
  int side = 0;             ///< depth: +1 background at higher columns; paint: +1 brighter at higher columns
  Eigen::Vector3d point;    ///< the edge point
  Eigen::Vector3d across;   ///< unit, along the ring toward the background / the bright side
  double strength = 0.0;    ///< paint: the step (non-maximum suppression)
  double fg_intensity = 0.0, bg_range = 0.0, bg_intensity = 0.0, intensity = 0.0;
  bool sky = false;         ///< depth: no return beyond (bg_range 0)
  bool dropout = false;     ///< depth: the firing next to the foreground returned nothing
  int up = -1, down = -1;   ///< linked candidate index on the row above / below
};

struct Ring {
  const SphericalImage& img;
  const RingEdgeOptions& o;
  float iscale;
  std::vector<int> cols;  ///< filled columns of the row, ascending
  int row = 0;
  Eigen::Vector3d P(int k) const { return img.fg_centroid[img.pixel(cols[k], row)].cast<double>(); }
  double R(int k) const { return img.min_range[img.pixel(cols[k], row)]; }
  double I(int k) const { return img.intensity[img.pixel(cols[k], row)] * iscale; }
  bool adjacent(int k) const {  ///< cols[k] and cols[k + 1] are ring neighbours
    return k >= 0 && k + 1 < static_cast<int>(cols.size()) && cols[k + 1] - cols[k] <= o.max_gap_px + 1;
  }
  double smooth(double r) const { return std::max(o.smooth_min, o.smooth_relative * r); }
  /// Points k, k+step, ... (n more) continue one surface without range jumps.
  bool continues(int k, int step, int n) const {
    for (int j = 0; j < n; ++j) {
      const int a = k + j * step, b = a + step;
      if (!adjacent(std::min(a, b))) return false;
      if (std::abs(R(a) - R(b)) > smooth(R(a))) return false;
    }
    return true;
  }
};

// A depth edge's intensities: the edge point's, and the foreground's averaged over it and the
// `more` points that continue it (fg + step, ...; checked to lie on the foreground), which the beam
// model reads.
void setForegroundIntensity(const Ring& g, int fg, int step, int more, Candidate* c) {
  double fi = g.I(fg);
  for (int j = 1; j <= more; ++j) fi += g.I(fg + j * step);
  c->intensity = g.I(fg);
  c->fg_intensity = fi / (1 + more);
}

// A post narrower than continuity_points + 1 columns, above thin_min_elevation_deg: the foreground
// that starts at fg runs on smoothly for m < continuity_points more points along `step`, then jumps
// back to a farther surface. Returns m (the post's points past fg), or -1 when it is no such post.
// Below the sensor such runs are mostly fence wires and foliage.
int thinPostPoints(const Ring& g, int fg, int step) {
  const RingEdgeOptions& o = g.o;
  if (!o.thin_posts) return -1;
  const Eigen::Vector3d a = g.P(fg);
  if (a.z() < std::sin(o.thin_min_elevation_deg * M_PI / 180.0) * a.norm()) return -1;
  for (int m = 0; m < o.continuity_points; ++m) {
    if (!g.continues(fg, step, m)) return -1;
    const int last = fg + m * step, next = last + step;
    if (next < 0 || next >= static_cast<int>(g.cols.size()) || !g.adjacent(std::min(last, next))) return -1;
    if (g.R(next) - g.R(last) > std::max(o.jump_min, o.jump_relative * g.R(last))) return m;
  }
  return -1;
}

void depthCandidates(const Ring& g, std::vector<Candidate>& out) {
  const RingEdgeOptions& o = g.o;
  for (int k = 0; k + 1 < static_cast<int>(g.cols.size()); ++k) {
    if (!g.adjacent(k)) continue;
    const double ra = g.R(k), rb = g.R(k + 1);
    int fg, bg, step;
    if (rb - ra > std::max(o.jump_min, o.jump_relative * ra)) fg = k, bg = k + 1, step = -1;
    else if (ra - rb > std::max(o.jump_min, o.jump_relative * rb)) fg = k + 1, bg = k, step = +1;
    else continue;
    // The foreground's points past fg: continuity_points on a surface, fewer on a thin post (whose
    // next point is background again, and must not enter the foreground's intensity).
    const int more = g.continues(fg, step, o.continuity_points) ? o.continuity_points : thinPostPoints(g, fg, step);
    if (more < 0) continue;
    const Eigen::Vector3d a = g.P(fg), b = g.P(bg);
    const Eigen::Vector3d ra_u = a.normalized();
    // The edge lies between the foreground's last firing and the ring's next one: half a column
    // beyond the foreground. When the next firing returned nothing (a dropout: a footprint that
    // straddles the edge often gives no echo that passes), the background's point is two or three
    // columns away, and the midpoint between the two would put the edge a column or more into the
    // background. On road-b 9 % of the depth candidates lie across a dropout
    // (RealCaptures.RoadBHasDepthJumpsAcrossDropouts); placed half a column out, the matched
    // fraction from the reference start rose from 0.377 to 0.384.
    const int columns = std::abs(g.cols[bg] - g.cols[fg]);
    const double t = 0.5 / std::max(1, columns);  // of the arc from a to b
    Eigen::Vector3d dir = ((1.0 - t) * ra_u + t * b.normalized()).normalized();
    Candidate c;
    c.dropout = columns > 1;
    c.col = g.cols[fg];
    c.kind = kDepth;
    c.side = bg > fg ? +1 : -1;
    c.point = dir * a.norm();
    Eigen::Vector3d across = b.normalized() - ra_u;
    across -= across.dot(dir) * dir;
    if (across.norm() < 1e-12) continue;
    c.across = across.normalized();
    setForegroundIntensity(g, fg, step, more, &c);
    c.bg_range = g.R(bg);
    c.bg_intensity = g.I(bg);
    out.push_back(c);
  }
}

// The last return of a ring before the sky: the columns beyond it hold no return for sky_gap_px or
// more, and the point lies above sky_min_elevation_deg. The edge lies half a column beyond the
// foreground's last bearing, like a range jump's (between the two bearings).
void skyCandidates(const Ring& g, std::vector<Candidate>& out) {
  const RingEdgeOptions& o = g.o;
  const int n = static_cast<int>(g.cols.size()), W = g.img.width;
  if (n < 2) return;
  const double min_sin_el = std::sin(o.sky_min_elevation_deg * M_PI / 180.0);
  for (int k = 0; k < n; ++k) {
    for (int step : {-1, +1}) {  // step: from the edge into the foreground
      // Empty columns on the other side of k (wrapping around the 360 degrees).
      const int other = (k - step + n) % n;
      const int gap = step < 0 ? (g.cols[other] - g.cols[k] - 1 + W) % W : (g.cols[k] - g.cols[other] - 1 + W) % W;
      if (gap < o.sky_gap_px) continue;
      if (k + step < 0 || k + step >= n) continue;  // the point inside, for the direction along the ring
      if (!g.continues(k, step, o.continuity_points)) continue;
      const Eigen::Vector3d a = g.P(k);
      const double range = a.norm();
      if (!(range > 0.0) || a.z() < min_sin_el * range) continue;
      const Eigen::Vector3d ray = a / range;
      const Eigen::Vector3d inner = g.P(k + step);
      Eigen::Vector3d across = a - inner;  // along the ring, away from the foreground
      across -= across.dot(ray) * ray;
      if (across.norm() < 1e-9) continue;
      across.normalize();
      const double half = 0.5 * g.img.res_az * std::sqrt(std::max(0.0, 1.0 - ray.z() * ray.z()));
      Candidate c;
      c.col = g.cols[k];
      c.kind = kDepth;
      c.side = step < 0 ? +1 : -1;  // +1: background (sky) at higher columns
      c.point = (ray + std::tan(half) * across).normalized() * range;
      c.across = across;
      setForegroundIntensity(g, k, step, o.continuity_points, &c);
      c.sky = true;
      out.push_back(c);
    }
  }
}

void paintCandidates(const Ring& g, std::vector<Candidate>& out) {
  const RingEdgeOptions& o = g.o;
  const int w = o.paint_window, n = static_cast<int>(g.cols.size());
  std::vector<Candidate> raw;
  for (int k = w - 1; k + w < n; ++k) {
    if (!g.continues(k - (w - 1), +1, 2 * w - 1)) continue;  // k-w+1 .. k+w on one surface
    double lo_side = 0.0, hi_side = 0.0;
    for (int j = 0; j < w; ++j) lo_side += g.I(k - j), hi_side += g.I(k + 1 + j);
    lo_side /= w;
    hi_side /= w;
    const double bright = std::max(lo_side, hi_side), dark = std::min(lo_side, hi_side);
    if (bright - dark < o.paint_min_step || bright < o.paint_min_ratio * std::max(dark, 1.0)) continue;
    // The window's points on a line: a ring on a plane is locally straight; foliage is not.
    const Eigen::Vector3d e0 = g.P(k - (w - 1)), e1 = g.P(k + w);
    const Eigen::Vector3d u = (e1 - e0).normalized();
    const double tol = o.line_tolerance + o.line_tolerance_relative * g.R(k);
    bool line = true;
    for (int j = k - (w - 1) + 1; j < k + w && line; ++j) {
      const Eigen::Vector3d v = g.P(j) - e0;
      line = (v - v.dot(u) * u).norm() <= tol;
    }
    if (!line) continue;
    Candidate c;
    c.col = g.cols[k];
    c.kind = kPaint;
    c.side = hi_side > lo_side ? +1 : -1;
    c.point = 0.5 * (g.P(k) + g.P(k + 1));
    c.across = u * double(c.side);  // over the window: two neighbours alone are noisy
    c.strength = std::abs(g.I(k + 1) - g.I(k));
    c.intensity = 0.5 * (g.I(k) + g.I(k + 1));
    raw.push_back(c);
  }
  // Non-maximum suppression: a step spread over a mixed point fires on two neighbouring pairs.
  for (std::size_t i = 0; i < raw.size(); ++i) {
    bool best = true;
    for (std::size_t j = 0; j < raw.size() && best; ++j)
      if (j != i && raw[j].side == raw[i].side && std::abs(raw[j].col - raw[i].col) <= o.max_gap_px + 2)
        best = raw[j].strength < raw[i].strength || (raw[j].strength == raw[i].strength && j > i);
    if (best) out.push_back(raw[i]);
  }
}

}  // namespace

std::vector<LidarEdgePoint> extractRingEdges(const SphericalImage& img, const RingEdgeOptions& o, bool depth,
                                             bool paint, RingEdgeStats* stats) {
  o.check();
  if (img.grid != ImageGrid::kRing) throw Error("RingEdgeOptions", "ring edges need a ring-grid image");
  const int H = img.height, W = img.width;
  float imax = 0.f;
  for (float v : img.intensity) imax = std::max(imax, v);
  const float iscale = imax <= 1.0f ? 255.f : 1.f;  // normalised intensities -> 0..255

  std::vector<std::vector<Candidate>> rows(H);
  for (int r = 0; r < H; ++r) {
    Ring g{img, o, iscale, {}, r};
    for (int c = 0; c < W; ++c)
      if (img.filled(img.pixel(c, r))) g.cols.push_back(c);
    if (depth) depthCandidates(g, rows[r]);
    if (depth && o.sky_edges) skyCandidates(g, rows[r]);
    if (paint) paintCandidates(g, rows[r]);
  }
  RingEdgeStats st;
  for (const auto& row : rows)
    for (const auto& c : row) {
      ++(c.kind == kDepth ? st.depth_candidates : st.paint_candidates);
      st.depth_dropout_candidates += c.dropout;
    }

  // Links to the nearest candidate of the same kind and side on the adjacent rings.
  auto link = [&](const Candidate& c, int r2) {
    int best = -1, best_dc = o.confirm_px + 1;
    for (int j = 0; j < static_cast<int>(rows[r2].size()); ++j) {
      const Candidate& d = rows[r2][j];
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
  // Chains: union-find over the links (either direction).
  std::vector<int> base(H + 1, 0);
  for (int r = 0; r < H; ++r) base[r + 1] = base[r] + static_cast<int>(rows[r].size());
  std::vector<int> parent(base[H]);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (int r = 0; r < H; ++r)
    for (int j = 0; j < static_cast<int>(rows[r].size()); ++j) {
      const Candidate& c = rows[r][j];
      if (c.up >= 0) parent[find(base[r] + j)] = find(base[r - 1] + c.up);
      if (c.down >= 0) parent[find(base[r] + j)] = find(base[r + 1] + c.down);
    }
  std::vector<int> chain(base[H], 0);
  for (int i = 0; i < base[H]; ++i) ++chain[find(i)];

  std::vector<LidarEdgePoint> out_depth, out_paint;
  for (int r = 0; r < H; ++r)
    for (int j = 0; j < static_cast<int>(rows[r].size()); ++j) {
      const Candidate& c = rows[r][j];
      if (chain[find(base[r] + j)] < o.min_chain) continue;
      const Eigen::Vector3d a = c.up >= 0 ? rows[r - 1][c.up].point : c.point;
      const Eigen::Vector3d b = c.down >= 0 ? rows[r + 1][c.down].point : c.point;
      LidarEdgePoint e;
      e.point = c.point;
      e.range = c.point.norm();
      e.intensity = c.intensity;
      if ((b - a).norm() > 1e-6) e.direction = (b - a).normalized();
      const Eigen::Vector3d ray = c.point / e.range;
      if (c.kind == kDepth) {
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
        out_depth.push_back(e);
      } else {
        e.type = EdgeType::kIntensity;
        if (e.direction.squaredNorm() > 0.5) {
          Eigen::Vector3d nrm = c.across.cross(e.direction);
          if (nrm.norm() > 1e-9) {
            nrm.normalize();
            e.normal = nrm.dot(ray) > 0.0 ? Eigen::Vector3d(-nrm) : nrm;
          }
        }
        out_paint.push_back(e);
      }
    }
  // Across rings (cross_ring_edges.hpp, cross_ring_paint.hpp), on the rows' elevations.
  const bool cross_depth = depth && o.cross_edges, cross_paint = paint && o.cross_paint;
  if (cross_depth || cross_paint) {
    const RingGrid grid{img, o, iscale};
    const std::vector<double> elevation = ringRowElevations(img);
    if (cross_depth) {
      const std::vector<LidarEdgePoint> cross = extractCrossRingEdges(grid, elevation);
      out_depth.insert(out_depth.end(), cross.begin(), cross.end());
    }
    if (cross_paint) {
      const std::vector<LidarEdgePoint> cross = extractCrossRingPaint(grid, elevation);
      out_paint.insert(out_paint.end(), cross.begin(), cross.end());
    }
  }
  st.depth_points = out_depth.size();
  st.paint_points = out_paint.size();
  if (stats) *stats = st;
  out_depth.insert(out_depth.end(), out_paint.begin(), out_paint.end());
  return out_depth;
}

}  // namespace mfcalib::calib
