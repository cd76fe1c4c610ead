// Edge candidates along one ring of a spinning LiDAR (ring_candidates.hpp).
#include "lidar_edges/ring_candidates.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mfcalib::calib {

namespace {

// One row of the ring-grid image: its filled columns, their points, ranges and intensities.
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
void setForegroundIntensity(const Ring& g, int fg, int step, int more, RingCandidate* c) {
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

void depthCandidates(const Ring& g, std::vector<RingCandidate>& out) {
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
    RingCandidate c;
    c.dropout = columns > 1;
    c.col = g.cols[fg];
    c.kind = RingEdgeKind::kDepth;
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
void skyCandidates(const Ring& g, std::vector<RingCandidate>& out) {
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
      RingCandidate c;
      c.col = g.cols[k];
      c.kind = RingEdgeKind::kDepth;
      c.side = step < 0 ? +1 : -1;  // +1: background (sky) at higher columns
      c.point = (ray + std::tan(half) * across).normalized() * range;
      c.across = across;
      setForegroundIntensity(g, k, step, o.continuity_points, &c);
      c.sky = true;
      out.push_back(c);
    }
  }
}

void paintCandidates(const Ring& g, std::vector<RingCandidate>& out) {
  const RingEdgeOptions& o = g.o;
  const int w = o.paint_window, n = static_cast<int>(g.cols.size());
  std::vector<RingCandidate> raw;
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
    RingCandidate c;
    c.col = g.cols[k];
    c.kind = RingEdgeKind::kPaint;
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

std::vector<RingCandidate> ringCandidates(const SphericalImage& img, const RingEdgeOptions& o, float iscale, int row,
                                          bool depth, bool paint) {
  Ring g{img, o, iscale, {}, row};
  for (int c = 0; c < img.width; ++c)
    if (img.filled(img.pixel(c, row))) g.cols.push_back(c);
  std::vector<RingCandidate> out;
  if (depth) depthCandidates(g, out);
  if (depth && o.sky_edges) skyCandidates(g, out);
  if (paint) paintCandidates(g, out);
  return out;
}

}  // namespace mfcalib::calib
