// Depth edges across the rings of a spinning LiDAR (cross_ring_edges.hpp).
#include "mfcalib/calib/lidar_edges/cross_ring_edges.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mfcalib::calib {
std::vector<double> ringRowElevations(const SphericalImage& img) {
  std::vector<double> el(img.height, std::nan(""));
  for (int r = 0; r < img.height; ++r) {
    double sum = 0.0;
    int n = 0;
    for (int c = 0; c < img.width; ++c) {
      const int p = img.pixel(c, r);
      if (!img.filled(p)) continue;
      const Eigen::Vector3d q = img.fg_centroid[p].cast<double>();
      sum += std::atan2(q.z(), std::hypot(q.x(), q.y()));
      ++n;
    }
    if (n > 0) el[r] = sum / n;
  }
  return el;
}

// Measured across the surface, not along the ray: on the ground, seen at a few degrees, a range
// along the ray would swing by metres with centimetres of height noise.
double offRingSurface(const Eigen::Vector3d& a, const Eigen::Vector3d& c, const Eigen::Vector3d& b) {
  const Eigen::Vector2d A(std::hypot(a.x(), a.y()), a.z()), C(std::hypot(c.x(), c.y()), c.z()),
      B(std::hypot(b.x(), b.y()), b.z());
  const Eigen::Vector2d u = A - C, v = B - C;
  if (u.norm() < 1e-9) return v.norm();
  return std::abs(u.x() * v.y() - u.y() * v.x()) / u.norm();
}

namespace {

// Column c of row r is a candidate against row r2 = r + step: 0 no, 1 background, 2 sky.
int classify(const RingGrid& g, const std::vector<double>& elevation, int c, int r, int step, double* bg_range, double* bg_intensity, double* bg_el) {
  const int r2 = r + step, r3 = r - step;
  const double Ra = g.R(c, r);
  int filled = 0;
  double far = 0.0, far_i = 0.0;
  int nearest_c = -1;
  for (int dc = -1; dc <= 1; ++dc) {
    if (!g.filled(c + dc, r2)) continue;
    const double rb = g.R(c + dc, r2);
    if (rb - Ra <= g.jump(Ra)) return 0;  // something as near within a column: no edge
    ++filled;
    if (nearest_c < 0 || dc == 0) nearest_c = c + dc;
    far += rb;
    far_i += g.I(c + dc, r2);
  }
  const Eigen::Vector3d a = g.P(c, r);
  if (filled == 0) {
    // Sky: only above the foreground, and above the elevation below which a dark or far surface may
    // give no return.
    if (step > 0 || std::isnan(elevation[r2])) return 0;
    if (a.z() < std::sin(g.o.sky_min_elevation_deg * M_PI / 180.0) * a.norm()) return 0;
    *bg_range = 0.0;
    *bg_intensity = 0.0;
    *bg_el = elevation[r2];
    return 2;
  }
  const Eigen::Vector3d b = g.P(nearest_c, r2);
  // The foreground's surface continued past the edge, through the ring on the other side (its
  // return nearest to column c): on the ground the next ring is farther by metres but on that
  // surface, so no edge. A thin object (a lamp arm, a sign seen edge-on) has the far side
  // farther too. Without a return on the other side there is no telling: no edge.
  const int c3 = g.nearest(c, r3);
  if (c3 < 0) return 0;
  if (g.R(c3, r3) - Ra <= g.jump(Ra) && offRingSurface(a, g.P(c3, r3), b) <= g.surface(Ra)) return 0;
  *bg_range = far / filled;
  *bg_intensity = far_i / filled;
  *bg_el = std::atan2(b.z(), std::hypot(b.x(), b.y()));
  return 1;
}

struct Column {
  int c = 0, kind = 0;
  double bg_range = 0.0, bg_intensity = 0.0, bg_el = 0.0;
};

// Emits the run's edge points when the run is long, smooth and straight enough.
void emitRun(const RingGrid& g, int r, int step, const std::vector<Column>& run, std::vector<LidarEdgePoint>& out) {
  const RingEdgeOptions& o = g.o;
  if (static_cast<int>(run.size()) < o.cross_min_run) return;
  const Eigen::Vector3d e0 = g.P(run.front().c, r), e1 = g.P(run.back().c, r);
  if ((e1 - e0).norm() < 1e-6) return;
  const Eigen::Vector3d u = (e1 - e0).normalized();
  double fg_i = 0.0;
  for (const Column& k : run) {
    const Eigen::Vector3d p = g.P(k.c, r), v = p - e0;
    if ((v - v.dot(u) * u).norm() > o.line_tolerance + o.line_tolerance_relative * g.R(k.c, r)) return;  // not straight
    fg_i += g.I(k.c, r);
  }
  fg_i /= static_cast<double>(run.size());
  const int n = static_cast<int>(run.size());
  // The run's points every cross_stride columns, centred on the run.
  for (int k = ((n - 1) % o.cross_stride) / 2; k < n; k += o.cross_stride) {
    const Column& col = run[k];
    const Eigen::Vector3d a = g.P(col.c, r);
    const double range = a.norm();
    if (!(range > 0.0)) continue;
    const double az = std::atan2(a.y(), a.x());
    const double el_a = std::atan2(a.z(), std::hypot(a.x(), a.y()));
    const double el = 0.5 * (el_a + col.bg_el);
    const Eigen::Vector3d ray(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    // Toward the other ring: up for step -1 (the row above), down for +1.
    const Eigen::Vector3d up(-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el));
    LidarEdgePoint e;
    e.type = EdgeType::kDepthDiscontinuous;
    e.point = ray * range;
    e.range = range;
    Eigen::Vector3d d = u - u.dot(ray) * ray;
    if (d.norm() > 1e-9) e.direction = d.normalized();
    e.outward = step < 0 ? up : Eigen::Vector3d(-up);
    e.intensity = g.I(col.c, r);
    e.fg_intensity = fg_i;
    e.bg_range = col.bg_range;
    e.bg_intensity = col.bg_intensity;
    e.bg_absent = col.kind == 2;
    out.push_back(e);
  }
}

}  // namespace

std::vector<LidarEdgePoint> extractCrossRingEdges(const RingGrid& g, const std::vector<double>& elevation) {
  std::vector<LidarEdgePoint> out;
  const SphericalImage& img = g.img;
  const RingEdgeOptions& o = g.o;
  if (!o.cross_edges || img.grid != ImageGrid::kRing) return out;
  const double max_gap = o.cross_max_spacing_deg * M_PI / 180.0;
  for (int r = 0; r < img.height; ++r) {
    for (int step : {-1, +1}) {
      const int r2 = r + step;
      if (r2 < 0 || r2 >= img.height || std::isnan(elevation[r]) || std::isnan(elevation[r2])) continue;
      if (std::abs(elevation[r] - elevation[r2]) > max_gap) continue;
      std::vector<Column> run;
      int last_c = -1000;
      for (int c = 0; c < img.width; ++c) {
        if (!g.filled(c, r)) continue;
        Column col;
        col.c = c;
        col.kind = classify(g, elevation, c, r, step, &col.bg_range, &col.bg_intensity, &col.bg_el);
        // A run continues over ring neighbours of one kind on one smooth surface.
        const bool continues = !run.empty() && col.kind == run.back().kind && c - last_c <= o.max_gap_px + 1 &&
                               std::abs(g.R(c, r) - g.R(last_c, r)) <= g.smooth(g.R(c, r));
        if (!continues) {
          emitRun(g, r, step, run, out);
          run.clear();
        }
        if (col.kind) run.push_back(col);
        last_c = c;
      }
      emitRun(g, r, step, run, out);
    }
  }
  return out;
}

}  // namespace mfcalib::calib
