// Paint edges across the rings of a spinning LiDAR (cross_ring_paint.hpp).
#include "mfcalib/calib/lidar_edges/cross_ring_paint.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "mfcalib/calib/lidar_edges/cross_ring_edges.hpp"

namespace mfcalib::calib {
namespace {

// The ring-grid accessors, and the tests of a paint step between two rings.
struct Grid : RingGrid {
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
    std::vector<double> upper(img.width, std::nan("")), lower(img.width, 0.0);  // mean intensities
    std::vector<double> diffs;
    for (int c = 0; c < img.width; ++c) {
      if (!g.filled(c, r)) continue;
      const int c2 = g.nearest(c, r + 1);
      if (c2 < 0 || !g.oneSurface(c, r, c2)) continue;
      upper[c] = g.meanI(c, r);
      lower[c] = g.meanI(c2, r + 1);
      partner[r][c] = c2;
      diffs.push_back(lower[c] - upper[c]);
    }
    if (diffs.empty()) continue;
    std::nth_element(diffs.begin(), diffs.begin() + static_cast<long>(diffs.size() / 2), diffs.end());
    const double median = diffs.size() >= 10 ? diffs[diffs.size() / 2] : 0.0;
    for (int c = 0; c < img.width; ++c) {
      if (std::isnan(upper[c])) continue;
      // The upper ring read as the lower ring's laser would read it.
      const double up = upper[c] + median;
      const double bright = std::max(up, lower[c]), dark = std::min(up, lower[c]);
      if (bright - dark >= g.o.paint_min_step && bright >= g.o.paint_min_ratio * std::max(dark, 1.0))
        steps[r][c] = lower[c] - up;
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

std::vector<LidarEdgePoint> extractCrossRingPaint(const RingGrid& grid, const std::vector<double>& elevation) {
  std::vector<LidarEdgePoint> out;
  const SphericalImage& img = grid.img;
  const RingEdgeOptions& o = grid.o;
  if (!o.cross_paint || img.grid != ImageGrid::kRing) return out;
  const Grid g{grid};
  std::vector<std::vector<int>> partner;
  const std::vector<std::vector<double>> steps = pairSteps(g, elevation, partner);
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
