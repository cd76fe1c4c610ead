// Paint edges across the rings of a spinning LiDAR (cross_ring_paint.hpp).
#include "cross_ring_paint.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cross_ring_edges.hpp"

namespace mfcalib::calib {
namespace {

struct Grid {
  const SphericalImage& img;
  const RingEdgeOptions& o;
  float iscale;

  bool filled(int c, int r) const {
    return r >= 0 && r < img.height && c >= 0 && c < img.width && img.filled(img.pixel(c, r));
  }
  Eigen::Vector3d P(int c, int r) const { return img.fg_centroid[img.pixel(c, r)].cast<double>(); }
  double R(int c, int r) const { return img.min_range[img.pixel(c, r)]; }
  double I(int c, int r) const { return img.intensity[img.pixel(c, r)] * iscale; }
  double smooth(double range) const { return std::max(o.smooth_min, o.smooth_relative * range); }
  double surface(double range) const { return o.cross_surface_m + o.cross_surface_relative * range; }

  // The return of row r nearest to column c (c itself first), -1 when none within a column.
  int nearest(int c, int r) const {
    for (int dc : {0, -1, 1})
      if (filled(c + dc, r)) return c + dc;
    return -1;
  }
  // Mean intensity of row r around column c over the points on c's surface (smooth in range).
  double meanI(int c, int r) const {
    const int w = o.paint_window - 1;
    double sum = 0.0;
    int n = 0;
    for (int dc = -w; dc <= w; ++dc)
      if (filled(c + dc, r) && std::abs(R(c + dc, r) - R(c, r)) <= smooth(R(c, r))) sum += I(c + dc, r), ++n;
    return sum / n;  // n >= 1: c itself
  }
  // Column c of row r and its partner c2 of row r + 1 on one surface with the rings beyond them.
  bool oneSurface(int c, int r, int c2) const {
    const Eigen::Vector3d a = P(c, r), b = P(c2, r + 1);
    int tests = 0;
    const int c0 = nearest(c, r - 1), c3 = nearest(c2, r + 2);
    if (c0 >= 0) {
      if (offRingSurface(a, P(c0, r - 1), b) > surface(R(c, r))) return false;
      ++tests;
    }
    if (c3 >= 0) {
      if (offRingSurface(b, P(c3, r + 2), a) > surface(R(c2, r + 1))) return false;
      ++tests;
    }
    return tests > 0;
  }
};

constexpr double kNone = 0.0;  // no step at a column (a real step is at least paint_min_step)

// Per pair (r, r + 1) and column of row r: the signed intensity step (lower ring minus upper), with
// the pair's median step taken off, or kNone where there is no surface pair or the step is below the
// paint thresholds.
std::vector<std::vector<double>> pairSteps(const Grid& g, const std::vector<double>& elevation,
                                           std::vector<std::vector<int>>& partner) {
  const SphericalImage& img = g.img;
  const double max_gap = g.o.cross_paint_max_spacing_deg * M_PI / 180.0;
  std::vector<std::vector<double>> steps(img.height, std::vector<double>(img.width, kNone));
  partner.assign(img.height, std::vector<int>(img.width, -1));
  for (int r = 0; r + 1 < img.height; ++r) {
    if (std::isnan(elevation[r]) || std::isnan(elevation[r + 1]) || std::abs(elevation[r] - elevation[r + 1]) > max_gap)
      continue;
    std::vector<double> raw(img.width, std::nan(""));
    std::vector<double> diffs;
    for (int c = 0; c < img.width; ++c) {
      if (!g.filled(c, r)) continue;
      const int c2 = g.nearest(c, r + 1);
      if (c2 < 0 || !g.oneSurface(c, r, c2)) continue;
      raw[c] = g.meanI(c2, r + 1) - g.meanI(c, r);
      partner[r][c] = c2;
      diffs.push_back(raw[c]);
    }
    if (diffs.empty()) continue;
    std::nth_element(diffs.begin(), diffs.begin() + static_cast<long>(diffs.size() / 2), diffs.end());
    const double median = diffs.size() >= 10 ? diffs[diffs.size() / 2] : 0.0;
    for (int c = 0; c < img.width; ++c) {
      if (std::isnan(raw[c])) continue;
      const double upper = g.meanI(c, r) + median, lower = upper + (raw[c] - median);
      const double bright = std::max(upper, lower), dark = std::min(upper, lower);
      if (bright - dark >= g.o.paint_min_step && bright >= g.o.paint_min_ratio * std::max(dark, 1.0))
        steps[r][c] = lower - upper;
    }
  }
  return steps;
}

// Emits a run's edge points. A ring on a plane is a conic, straight only locally, so straightness
// (foliage and clutter are not straight) and the tangent are taken over kHalfWindow columns either
// side of each point, not over the run.
constexpr int kHalfWindow = 2;

void emitRun(const Grid& g, int r, const std::vector<int>& run, const std::vector<int>& partner,
             std::vector<LidarEdgePoint>& out) {
  const RingEdgeOptions& o = g.o;
  const int n = static_cast<int>(run.size());
  if (n < o.cross_min_run) return;
  for (int k = ((n - 1) % o.cross_stride) / 2; k < n; k += o.cross_stride) {
    const int c = run[static_cast<std::size_t>(k)], c2 = partner[static_cast<std::size_t>(c)];
    const int k0 = std::max(0, k - kHalfWindow), k1 = std::min(n - 1, k + kHalfWindow);
    const Eigen::Vector3d e0 = g.P(run[static_cast<std::size_t>(k0)], r), e1 = g.P(run[static_cast<std::size_t>(k1)], r);
    if ((e1 - e0).norm() < 1e-6) continue;
    const Eigen::Vector3d u = (e1 - e0).normalized();
    bool straight = true;
    for (int j = k0 + 1; j < k1 && straight; ++j) {
      const int cj = run[static_cast<std::size_t>(j)];
      const Eigen::Vector3d v = g.P(cj, r) - e0;
      straight = (v - v.dot(u) * u).norm() <= o.line_tolerance + o.line_tolerance_relative * g.R(cj, r);
    }
    if (!straight) continue;
    const Eigen::Vector3d a = g.P(c, r), b = g.P(c2, r + 1);
    LidarEdgePoint e;
    e.type = EdgeType::kIntensity;
    e.point = 0.5 * (a + b);
    e.range = e.point.norm();
    if (!(e.range > 0.0)) continue;
    const Eigen::Vector3d ray = e.point / e.range;
    Eigen::Vector3d d = u - u.dot(ray) * ray;
    if (d.norm() > 1e-9) e.direction = d.normalized();
    Eigen::Vector3d nrm = u.cross(b - a);
    if (nrm.norm() > 1e-9) {
      nrm.normalize();
      e.normal = nrm.dot(e.point) > 0.0 ? Eigen::Vector3d(-nrm) : nrm;  // toward the sensor
    }
    e.intensity = 0.5 * (g.meanI(c, r) + g.meanI(c2, r + 1));
    out.push_back(e);
  }
}

}  // namespace

std::vector<LidarEdgePoint> extractCrossRingPaint(const SphericalImage& img, const RingEdgeOptions& o, float iscale,
                                                  std::size_t* candidates) {
  std::vector<LidarEdgePoint> out;
  if (!o.cross_paint || img.grid != ImageGrid::kRing) return out;
  const Grid g{img, o, iscale};
  std::vector<std::vector<int>> partner;
  const std::vector<std::vector<double>> steps = pairSteps(g, ringRowElevations(img), partner);
  for (int r = 0; r + 1 < img.height; ++r) {
    // A candidate: a step that no neighbouring pair beats at this column with the same sign.
    auto candidate = [&](int c) {
      const double s = steps[r][c];
      if (s == kNone) return 0;
      for (int r2 : {r - 1, r + 1})
        if (r2 >= 0 && r2 + 1 < img.height && steps[r2][c] * s > 0.0 && std::abs(steps[r2][c]) > std::abs(s)) return 0;
      return s > 0.0 ? 1 : -1;
    };
    std::vector<int> run;
    int side = 0, last_c = -1000;
    for (int c = 0; c < img.width; ++c) {
      if (!g.filled(c, r)) continue;
      const int k = candidate(c);
      if (k && candidates) ++*candidates;
      const bool continues = !run.empty() && k == side && c - last_c <= o.max_gap_px + 1 &&
                             std::abs(g.R(c, r) - g.R(last_c, r)) <= g.smooth(g.R(c, r));
      if (!continues) {
        emitRun(g, r, run, partner[r], out);
        run.clear();
      }
      if (k) run.push_back(c);
      side = k;
      last_c = c;
    }
    emitRun(g, r, run, partner[r], out);
  }
  return out;
}

}  // namespace mfcalib::calib
