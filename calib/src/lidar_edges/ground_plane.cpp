// RANSAC ground plane on the spherical image (see ground_plane.hpp).
#include "mfcalib/calib/lidar_edges/ground_plane.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "mfcalib/calib/lidar_edges/voxel_planes.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void GroundPlaneOptions::check() const {
  if (!(max_tilt_deg > 0.0 && max_tilt_deg < 90.0) || !(min_depth_m >= 0.0) || !(tolerance_m > 0.0) ||
      iterations < 1 || sample_pixels < 100 || !(min_inlier_fraction >= 0.0 && min_inlier_fraction < 1.0) ||
      !(neighbour_deg > 0.0 && neighbour_deg <= 10.0))
    throw Error("GroundPlaneOptions", "need max_tilt_deg in (0, 90), min_depth_m >= 0, tolerance_m > 0, "
                                      "iterations >= 1, sample_pixels >= 100, min_inlier_fraction in [0, 1), neighbour_deg in (0, 10]");
}

bool GroundPlane::contains(const Eigen::Vector3d& x, const GroundPlaneOptions& o) const {
  // Range noise grows the band with range: 5 cm at 10 m, 10 cm at 20 m.
  const double tol = o.tolerance_m * std::max(1.0, x.norm() / 10.0);
  return found && std::abs(normal.dot(x) - offset) < tol;
}

namespace {

// A sampled pixel's foreground centroid, with those neighbour_deg above and below it.
struct Sample {
  Eigen::Vector3d x, up, down;
  bool has_up = false, has_down = false;
};

// Every stride-th filled pixel, for about o.sample_pixels samples. A pixel supports a plane only
// with the pixel neighbour_deg above or below it on the plane too: on a ground, the rows next to a
// point continue along the ground; a horizontal band across vertical walls and boards (three points
// at about one height on two of them define such a plane) leaves the plane within a few rows.
std::vector<Sample> samplePixels(const SphericalImage& img, const GroundPlaneOptions& o) {
  const int npix = img.width * img.height;
  const int dk = std::max(1, static_cast<int>(std::lround(o.neighbour_deg * M_PI / 180.0 / std::max(img.res_el, 1e-9))));
  std::vector<Sample> pts;
  const std::size_t filled = img.filled_pixels;
  const std::size_t stride = std::max<std::size_t>(1, filled / std::max<std::size_t>(1, o.sample_pixels));
  std::size_t k = 0;
  for (int p = 0; p < npix; ++p) {
    if (!img.filled(p) || k++ % stride != 0) continue;
    Sample s;
    s.x = img.fg_centroid[p].cast<double>();
    const int row = p / img.width, col = p % img.width;
    if (row - dk >= 0 && img.filled(img.pixel(col, row - dk))) {
      s.up = img.fg_centroid[img.pixel(col, row - dk)].cast<double>();
      s.has_up = true;
    }
    if (row + dk < img.height && img.filled(img.pixel(col, row + dk))) {
      s.down = img.fg_centroid[img.pixel(col, row + dk)].cast<double>();
      s.has_down = true;
    }
    pts.push_back(s);
  }
  return pts;
}

bool supports(const GroundPlane& g, const Sample& s, const GroundPlaneOptions& o) {
  return g.contains(s.x, o) && ((s.has_up && g.contains(s.up, o)) || (s.has_down && g.contains(s.down, o)));
}

struct Hypothesis {
  std::size_t count = 0;  // samples supporting it
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
};

// RANSAC over planes through three samples (streams from (seed, iteration)) that can be a floor
// below the sensor: the one most samples support.
Hypothesis bestHypothesis(const std::vector<Sample>& pts, const GroundPlaneOptions& o) {
  const double cos_tilt = std::cos(o.max_tilt_deg * M_PI / 180.0);
  Hypothesis best;
  for (int it = 0; it < o.iterations; ++it) {
    const std::uint64_t h = splitMix64(o.seed * 0x100000001B3ULL + static_cast<std::uint64_t>(it));
    const Eigen::Vector3d& a = pts[h % pts.size()].x;
    const Eigen::Vector3d& b = pts[splitMix64(h + 1) % pts.size()].x;
    const Eigen::Vector3d& c = pts[splitMix64(h + 2) % pts.size()].x;
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.z() < 0.0) n = -n;
    const double off = n.dot(a);
    if (n.z() < cos_tilt || off > -o.min_depth_m) continue;  // not a floor below the sensor
    GroundPlane cand;
    cand.found = true;
    cand.normal = n;
    cand.offset = off;
    std::size_t count = 0;
    for (const auto& x : pts) count += supports(cand, x, o) ? 1 : 0;
    if (count > best.count) best = {count, n, off};
  }
  return best;
}

// Least-squares refit on the inliers (fitPlanePca), keeping the upward orientation.
GroundPlane refitOnInliers(const std::vector<Sample>& pts, const Hypothesis& h, const GroundPlaneOptions& o) {
  GroundPlane best;
  best.found = true;
  best.normal = h.normal;
  best.offset = h.offset;
  VoxelPlane fit;
  std::vector<Eigen::Vector3f> inliers;
  for (const auto& x : pts)
    if (supports(best, x, o)) inliers.push_back(x.x.cast<float>());
  std::vector<std::uint32_t> idx(inliers.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
  const std::size_t n_in = inliers.size();
  if (fitPlanePca(inliers.data(), idx.data(), n_in, fit)) {
    const double up = fit.normal.z() < 0.0 ? -1.0 : 1.0;
    best.normal = up * fit.normal;
    best.offset = up * fit.offset;
  }
  best.inlier_fraction = static_cast<double>(n_in) / static_cast<double>(pts.size());
  return best;
}

}  // namespace

GroundPlane findGroundPlane(const SphericalImage& img, const GroundPlaneOptions& o) {
  if (img.width * img.height <= 0) return GroundPlane{};
  const std::vector<Sample> pts = samplePixels(img, o);
  if (pts.size() < 100) return GroundPlane{};
  const Hypothesis best = bestHypothesis(pts, o);
  if (best.count < o.min_inlier_fraction * static_cast<double>(pts.size())) return GroundPlane{};
  return refitOnInliers(pts, best, o);
}

std::vector<std::uint8_t> groundPixels(const SphericalImage& img, const GroundPlane& ground, const GroundPlaneOptions& o) {
  const int npix = img.width * img.height;
  std::vector<std::uint8_t> cls(static_cast<std::size_t>(npix), 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, npix), [&](const auto& r) {
    for (int p = r.begin(); p != r.end(); ++p)
      if (img.filled(p))
        cls[static_cast<std::size_t>(p)] = ground.found && ground.contains(img.fg_centroid[p].cast<double>(), o) ? 2 : 1;
  });
  return cls;
}

// The echo of a diffuse surface falls with the cosine of its incidence, so a paint line on a plaza
// seen from 1.6 m steps 6 grey levels at 10 m and 2 at 16 m (open scene, plaza 0.3 / paint 0.65
// reflectivity), under any fixed Canny threshold; divided by that cosine it steps about 35
// wherever it is. Only the ground: its normal is known exactly (one plane for the whole scan),
// where a per-pixel normal from the centroids carries their range noise, and on walls seen
// obliquely that noise, multiplied into a bright intensity, made Canny outline thousands of false
// edges (office, corridor). The floor min_cos keeps the ground near the horizon from being
// amplified without bound.
void divideByGroundIncidence(const SphericalImage& img, const GroundPlane& ground, const std::vector<std::uint8_t>& on_ground,
                             double min_cos, float* intensity) {
  if (!ground.found) return;
  const int npix = img.width * img.height;
  tbb::parallel_for(tbb::blocked_range<int>(0, npix), [&](const auto& r) {
    for (int p = r.begin(); p != r.end(); ++p) {
      if (on_ground[static_cast<std::size_t>(p)] != 2) continue;
      const Eigen::Vector3d P = img.fg_centroid[p].cast<double>();
      const double c = std::abs(ground.normal.dot(P.normalized()));
      intensity[p] = static_cast<float>(intensity[p] / std::max(c, min_cos));
    }
  });
}

std::vector<std::uint8_t> groundBorder(const SphericalImage& img, const std::vector<std::uint8_t>& cls) {
  const int W = img.width, H = img.height;
  std::vector<std::uint8_t> border(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0);
  const auto mark = [&](int a, int b) {
    const std::uint8_t ca = cls[static_cast<std::size_t>(a)], cb = cls[static_cast<std::size_t>(b)];
    if (ca && cb && ca != cb) border[static_cast<std::size_t>(a)] = border[static_cast<std::size_t>(b)] = 1;
  };
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      const int p = img.pixel(col, row);
      if (col + 1 < W) mark(p, img.pixel(col + 1, row));
      if (row + 1 < H) mark(p, img.pixel(col, row + 1));
    }
  return border;
}

}  // namespace mfcalib::calib
