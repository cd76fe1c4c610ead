// 3D edge points from the edge pixels of the spherical image (spherical_edge_points.hpp).
#include "lidar_edges/spherical_edge_points.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>

#include "lidar_edges/pca.hpp"

namespace mfcalib::calib {

namespace {

// Per-thread buffers, reused from pixel to pixel.
struct Buf {
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::pair<double, std::uint32_t>> proj;
  std::vector<float> fg_int;
  std::vector<std::pair<double, int>> side;  // (angle along out, +1 fg / -1 bg) near the edge
};

Eigen::Vector3d canonicalSign(Eigen::Vector3d d) {
  int big = 0;
  d.cwiseAbs().maxCoeff(&big);
  return d(big) < 0 ? Eigen::Vector3d(-d) : d;
}

// Where the foreground ends along `out` when its points and the background's interleave: near
// the detection threshold the echo of one pulse wins and that of its neighbour loses, so the
// outermost foreground point is the extreme of a spread, not its middle, and the midpoint rule
// alone would put the edge outward by about half that spread. The boundary t with the fewest
// points on the wrong side (fg beyond t, bg before it) is the middle of the spread; where the
// two sides do not overlap it is the gap between them. `side` holds (angle, +1 fg / -1 bg);
// among equally good boundaries the middle of their span is taken. The result stays within
// `limit` of `fallback` (corners, where "beyond" is not one direction).
double separatingBoundary(std::vector<std::pair<double, int>>& side, double fallback, double limit) {
  std::sort(side.begin(), side.end());
  int errors = 0, n_bg = 0;
  for (const auto& s : side) errors += s.second > 0 ? 1 : 0, n_bg += s.second < 0 ? 1 : 0;
  if (errors == 0 || n_bg == 0) return fallback;
  int best = errors;
  double lo = NAN, hi = NAN;
  for (std::size_t i = 0; i + 1 < side.size(); ++i) {
    errors += side[i].second > 0 ? -1 : 1;  // t moved past point i
    if (side[i + 1].first <= side[i].first) continue;  // no boundary between equal angles
    if (errors < best) {
      best = errors;
      lo = side[i].first;
      hi = side[i + 1].first;
    } else if (errors == best && std::isfinite(lo)) {
      hi = side[i + 1].first;
    }
  }
  if (!std::isfinite(lo)) return fallback;
  return std::clamp(0.5 * (lo + hi), fallback - limit, fallback + limit);
}

// Tangent: principal axis of the same chain's pixels nearby (zero when they do not form a line).
Eigen::Vector3d chainTangent(const EdgeImage& x, const cv::Mat& chains, int col, int row, int label, Buf& b) {
  const int tw = x.opt.tangent_window_px;
  b.pts.clear();
  for (int dy = -tw; dy <= tw; ++dy)
    for (int dx = -tw; dx <= tw; ++dx)
      if (x.inside(col + dx, row + dy) && chains.ptr<int>()[x.img.pixel(col + dx, row + dy)] == label)
        b.pts.push_back(x.fg(x.img.pixel(col + dx, row + dy)));
  Pca pc;
  if (pca(b.pts, pc) && pc.ev(2) > 4.0 * pc.ev(1)) return canonicalSign(pc.axis2);
  return Eigen::Vector3d::Zero();
}

LidarEdgePoint intensityEdgePoint(const EdgeImage& x, int p, const Eigen::Vector3d& tangent,
                                  const IntensityEdgePixels& inten) {
  LidarEdgePoint e;
  e.direction = tangent;
  e.type = EdgeType::kIntensity;
  e.point = x.fg(p);
  e.normal = inten.normal[p].cast<double>();
  e.intensity = x.img.intensity[p];
  e.range = e.point.norm();
  e.primary = inten.primary.empty() || inten.primary.data[p] != 0;
  return e;
}

// Outward: perpendicular to the ray and to the edge, toward the background (`g`: the step toward
// the farther neighbours). Without a tangent, the step itself made perpendicular to the ray.
std::optional<Eigen::Vector3d> outwardDirection(const Eigen::Vector3d& ray, const Eigen::Vector3d& tangent,
                                                const Eigen::Vector3d& g) {
  Eigen::Vector3d out = ray.cross(tangent);
  if (out.norm() > 0.1) {
    out.normalize();
    if (out.dot(g) < 0.0) out = -out;
  } else {
    out = g - g.dot(ray) * ray;
    if (out.norm() < 1e-12) return std::nullopt;
    out.normalize();
  }
  return out;
}

struct Outermost {
  Eigen::Vector3d mean;  // of the outermost_points foreground points farthest along `out`
  double intensity;      // their mean intensity
  double angle;          // angular position along `out` (radians, small angles) of the outermost one
};

// The foreground points of the edge pixel reach only up to the last pulse that still hit the
// foreground, the background's nearest points start at the next pulse: the (inflated) edge lies
// between them. At ~1 point per 0.1 deg pixel (30 s of Avia) the outermost point alone sits half a
// point spacing inside, the bias the midpoint (movedToMidpoint) removes.
std::optional<Outermost> outermostForeground(const EdgeImage& x, int p, const Eigen::Vector3d& out, Buf& b) {
  const SphericalImage& img = x.img;
  const double d = img.min_range[p];
  const float lim = static_cast<float>(d + 0.5 * x.thr(d));
  b.proj.clear();
  for (std::uint32_t q = img.offsets[p]; q < img.offsets[p + 1]; ++q)
    if (img.slot_range[q] <= lim) b.proj.push_back({img.slotPoint(q).cast<double>().dot(out), q});
  if (b.proj.empty()) return std::nullopt;
  const std::size_t m = std::min<std::size_t>(b.proj.size(), x.opt.depth.outermost_points);
  std::partial_sort(b.proj.begin(), b.proj.begin() + static_cast<std::ptrdiff_t>(m), b.proj.end(),
                    [](const auto& a, const auto& c) {
                      return a.first != c.first ? a.first > c.first : a.second < c.second;
                    });
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  double isum = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    pos += img.slotPoint(b.proj[j].second).cast<double>();
    isum += img.slotIntensity(b.proj[j].second);
  }
  pos /= double(m);
  const Eigen::Vector3d outer = img.slotPoint(b.proj[0].second).cast<double>();
  return Outermost{pos, isum / double(m), outer.normalized().dot(out)};
}

struct Beyond {
  double angle = INFINITY;  // of the nearest background point beyond the outermost foreground one
  double range_sum = 0.0, intensity_sum = 0.0;  // over the background pixels around
  int pixels = 0;
};

// The 3x3 neighbourhood of the edge pixel p = (col, row) beyond the foreground: the nearest
// background point along `out` past the angle a_fg, and the background pixels' median ranges and
// intensities. With overlap_boundary, b.side receives every foreground and background point's angle.
Beyond backgroundBeyond(const EdgeImage& x, int col, int row, const Eigen::Vector3d& out, double a_fg, Buf& b) {
  const SphericalImage& img = x.img;
  const int p = img.pixel(col, row);
  const double d = img.min_range[p];
  const float bg_lim = static_cast<float>(d + x.thr(d));
  Beyond bg;
  b.side.clear();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (!x.inside(col + dx, row + dy)) continue;
      const int q = img.pixel(col + dx, row + dy);
      if (!img.filled(q)) continue;
      for (std::uint32_t s = img.offsets[q]; s < img.offsets[q + 1]; ++s) {
        const bool fg = std::abs(img.slot_range[s] - d) <= 0.5 * x.thr(d);
        if (!fg && img.slot_range[s] <= bg_lim) continue;
        const double a = img.slotPoint(s).cast<double>().normalized().dot(out);
        if (x.opt.depth.overlap_boundary) b.side.push_back({a, fg ? 1 : -1});
        if (!fg && a > a_fg) bg.angle = std::min(bg.angle, a);
      }
      if (q != p && img.min_range[q] > bg_lim) {
        bg.range_sum += img.median_range[q];
        bg.intensity_sum += img.intensity[q];
        ++bg.pixels;
      }
    }
  return bg;
}

// The mean outermost point moved out, perpendicular to its ray, to halfway between the outermost
// foreground point and the nearest background point (or to separatingBoundary's boundary), when
// that gap is under two pixels.
Eigen::Vector3d movedToMidpoint(const EdgeImage& x, const Outermost& fg, const Beyond& bg, const Eigen::Vector3d& out,
                                std::vector<std::pair<double, int>>& side) {
  Eigen::Vector3d pos = fg.mean;
  const double pixel_rad = std::max(x.img.res_az, x.img.res_el);
  if (x.opt.depth.midpoint && std::isfinite(bg.angle) && bg.angle - fg.angle < 2.0 * pixel_rad) {
    double a_edge = fg.angle + 0.5 * (bg.angle - fg.angle);
    if (x.opt.depth.overlap_boundary) a_edge = separatingBoundary(side, a_edge, pixel_rad);
    const double shift = a_edge - pos.normalized().dot(out);
    pos += out * (shift * pos.norm());
  }
  return pos;
}

struct ForegroundSurface {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // facing the sensor; zero when not planar
  std::optional<double> intensity;                    // none without foreground points around
};

// Normal of the foreground surface: PCA of the nearby pixels at about the same range. The
// foreground's whole-footprint intensity (what the echo model needs) is the 90th percentile of the
// intensities of their points at the foreground's range: a pixel's mean would mix in the background
// points it also holds, and most points near the edge saw only part of the footprint (measured on
// the beam scene's top board at 14 m: pixel means gave 30, the upper quartile 50, the 90th
// percentile 68, for a board whose points away from the edge read 126; with the means the
// correction fell 1.5 px short).
ForegroundSurface foregroundSurface(const EdgeImage& x, int col, int row, const cv::Mat& depth_mask, Buf& b) {
  const SphericalImage& img = x.img;
  const int p = img.pixel(col, row), nw = x.opt.depth.normal_window_px;
  const double d = img.min_range[p];
  b.pts.clear();
  b.fg_int.clear();
  for (int dy = -nw; dy <= nw; ++dy)
    for (int dx = -nw; dx <= nw; ++dx) {
      if (!x.inside(col + dx, row + dy)) continue;
      const int q = img.pixel(col + dx, row + dy);
      if (img.filled(q) && std::abs(img.min_range[q] - d) < x.thr(d)) {
        b.pts.push_back(x.fg(q));
        if (q != p && !depth_mask.data[q])
          for (std::uint32_t sl = img.offsets[q]; sl < img.offsets[q + 1]; ++sl)
            if (std::abs(img.slot_range[sl] - d) < x.thr(d)) b.fg_int.push_back(img.slotIntensity(sl));
      }
    }
  ForegroundSurface s;
  if (!b.fg_int.empty()) {
    const auto qi = b.fg_int.begin() + static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(b.fg_int.size() - 1));
    std::nth_element(b.fg_int.begin(), qi, b.fg_int.end());
    s.intensity = *qi;
  }
  const double tol = std::max(x.opt.depth.planar_rms, x.opt.depth.planar_rms_relative * d);
  Pca pc;
  if (pca(b.pts, pc) && pc.n >= 6 && std::sqrt(pc.ev(0)) < tol && pc.ev(1) > 4.0 * pc.ev(0))
    s.normal = pc.axis0.dot(pc.mean) > 0.0 ? Eigen::Vector3d(-pc.axis0) : pc.axis0;
  return s;
}

// Position (DepthDiscontinuousOptions, spherical_edges.hpp): the mean of the outermost foreground
// points moved out to the midpoint of the gap; then the background beyond and the foreground surface.
std::optional<LidarEdgePoint> depthEdgePoint(const EdgeImage& x, int col, int row, const Eigen::Vector3d& tangent,
                                             const DepthJumps& depth, Buf& b) {
  const int p = x.img.pixel(col, row);
  const Eigen::Vector3d ray = x.fg(p).normalized();
  const std::optional<Eigen::Vector3d> out = outwardDirection(ray, tangent, depth.toward_background[p].cast<double>());
  if (!out) return std::nullopt;
  const std::optional<Outermost> fg = outermostForeground(x, p, *out, b);
  if (!fg) return std::nullopt;
  const Beyond bg = backgroundBeyond(x, col, row, *out, fg->angle, b);
  LidarEdgePoint e;
  e.type = EdgeType::kDepthDiscontinuous;
  e.direction = tangent;
  e.point = movedToMidpoint(x, *fg, bg, *out, b.side);
  if (bg.pixels > 0) {
    e.bg_range = bg.range_sum / bg.pixels;
    e.bg_intensity = bg.intensity_sum / bg.pixels;
  }
  e.intensity = fg->intensity;
  e.range = e.point.norm();
  // Perpendicular to the ray of the point itself (not only of the pixel's centroid).
  const Eigen::Vector3d ray_e = e.point / std::max(e.range, 1e-12);
  e.outward = (*out - out->dot(ray_e) * ray_e).normalized();
  const ForegroundSurface surface = foregroundSurface(x, col, row, depth.mask, b);
  e.fg_intensity = surface.intensity ? *surface.intensity : e.intensity;
  e.normal = surface.normal;
  return e;
}

}  // namespace

SphericalEdgePoints edgePointsOfChains(const EdgeImage& x, const cv::Mat& depth_chains, const cv::Mat& intensity_chains,
                                       const DepthJumps& depth, const IntensityEdgePixels& intensity) {
  struct RowOut {
    std::vector<LidarEdgePoint> depth, inten;
  };
  std::vector<RowOut> rows(x.H);
  tbb::enumerable_thread_specific<Buf> bufs;
  tbb::parallel_for(tbb::blocked_range<int>(0, x.H), [&](const auto& r) {
    Buf& b = bufs.local();
    for (int row = r.begin(); row != r.end(); ++row)
      for (int col = 0; col < x.W; ++col) {
        const int p = x.img.pixel(col, row);
        if (const int label = depth_chains.ptr<int>()[p]) {
          const Eigen::Vector3d tangent = chainTangent(x, depth_chains, col, row, label, b);
          if (const auto e = depthEdgePoint(x, col, row, tangent, depth, b)) rows[row].depth.push_back(*e);
        }
        if (const int label = intensity_chains.ptr<int>()[p]) {
          const Eigen::Vector3d tangent = chainTangent(x, intensity_chains, col, row, label, b);
          rows[row].inten.push_back(intensityEdgePoint(x, p, tangent, intensity));
        }
      }
  });
  SphericalEdgePoints out;
  for (const auto& r : rows) out.depth.insert(out.depth.end(), r.depth.begin(), r.depth.end());
  for (const auto& r : rows) out.intensity.insert(out.intensity.end(), r.inten.begin(), r.inten.end());
  return out;
}

}  // namespace mfcalib::calib
