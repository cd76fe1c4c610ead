// Depth-discontinuous and intensity edges from the spherical image (spherical_edges.hpp).
#include "mfcalib/calib/lidar_edges/spherical_edges.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/error.hpp"
#include "lidar_edges/intensity_edge_pixels.hpp"
#include "lidar_edges/spherical_edge_points.hpp"

namespace mfcalib::calib {

void DepthDiscontinuousOptions::check() const {
  const char* who = "DepthDiscontinuousOptions";
  if (!(jump_min > 0.0)) throw Error(who, "jump_min must be > 0 m");
  if (!(jump_relative >= 0.0 && jump_relative < 1.0)) throw Error(who, "jump_relative must be in [0, 1)");
  if (outermost_points < 1) throw Error(who, "outermost_points must be >= 1");
  if (normal_window_px < 1 || normal_window_px > 20) throw Error(who, "normal_window_px must be in [1, 20]");
  if (!(planar_rms > 0.0) || !(planar_rms_relative >= 0.0))
    throw Error(who, "planar_rms must be > 0 m and planar_rms_relative >= 0");
}

void IntensityEdgeOptions::check() const {
  const char* who = "IntensityEdgeOptions";
  if (!(canny_low > 0.0 && canny_low <= canny_high))
    throw Error(who, "need 0 < canny_low <= canny_high");
  if (!(blur_sigma_px >= 0.0 && blur_sigma_px <= 10.0)) throw Error(who, "blur_sigma_px must be in [0, 10]");
  if (!(min_cos_incidence > 0.0 && min_cos_incidence <= 1.0)) throw Error(who, "min_cos_incidence must be in (0, 1]");
  ground.check();
  if (planar_window_px < 1 || planar_window_px > 20) throw Error(who, "planar_window_px must be in [1, 20]");
  if (!(planar_rms > 0.0) || !(planar_rms_relative >= 0.0))
    throw Error(who, "planar_rms must be > 0 m and planar_rms_relative >= 0");
  if (depth_edge_clearance_px < 0 || depth_edge_clearance_px > 20)
    throw Error(who, "depth_edge_clearance_px must be in [0, 20]");
  if (ground_border_clearance_px < -1 || ground_border_clearance_px > 20)
    throw Error(who, "ground_border_clearance_px must be in [-1, 20] (-1: off)");
}

void SphericalEdgeOptions::check() const {
  image.check();
  depth.check();
  intensity.check();
  ring.check();
  const char* who = "SphericalEdgeOptions";
  if (min_component_px < 1) throw Error(who, "min_component_px must be >= 1");
  if (tangent_window_px < 1 || tangent_window_px > 20) throw Error(who, "tangent_window_px must be in [1, 20]");
  if (border_margin_px < 0 || border_margin_px > 50) throw Error(who, "border_margin_px must be in [0, 50]");
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr int kDx[4] = {1, -1, 0, 0};
constexpr int kDy[4] = {0, 0, 1, -1};

void recordImage(const SphericalImage& img, SphericalEdgeStats* st) {
  st->grid = img.grid;
  st->rings_estimated = img.rings_estimated;
  st->width = img.width;
  st->height = img.height;
  st->points_mapped = img.points_mapped;
  st->filled_pixels = img.filled_pixels;
}

// Ring grids (spinning LiDARs): edges along and across the rings (ring_edges.hpp) instead of the
// 2D detector below.
std::vector<LidarEdgePoint> ringGridEdges(const SphericalImage& img, const SphericalEdgeOptions& opt, bool intensity,
                                          SphericalEdgeStats* st) {
  RingEdgeStats rs;
  std::vector<LidarEdgePoint> points = extractRingEdges(img, opt.ring, opt.depth.enabled, intensity, &rs);
  st->depth_pixels = rs.depth_candidates;
  st->depth_dropouts = rs.depth_dropout_candidates;
  st->canny_pixels = rs.paint_candidates;
  st->depth_points = rs.depth_points;
  st->intensity_points = rs.paint_points;
  return points;
}

// Support: filled pixels (single holes closed), away from empty regions and the image border.
cv::Mat edgeSupport(const SphericalImage& img, int border_margin_px) {
  const int W = img.width, H = img.height, npix = W * H;
  cv::Mat filled(H, W, CV_8U);
  for (int p = 0; p < npix; ++p) filled.data[p] = img.filled(p) ? 255 : 0;
  cv::Mat support;
  cv::morphologyEx(filled, support, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8U));
  const int mh = border_margin_px;
  const int mv = img.grid == ImageGrid::kRing ? std::min(mh, 1) : mh;
  if (mh > 0 || mv > 0)
    cv::erode(support, support, cv::Mat::ones(2 * mv + 1, 2 * mh + 1, CV_8U), cv::Point(-1, -1), 1,
              cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::bitwise_and(support, filled, support);
  return support;
}

// Is the step from the nearer pixel a to the farther pixel b (adjacent, along (dx, dy)) a real
// depth jump? Not when b continues the surface through a' (the pixel before a) and a: a slanted
// plane seen at a grazing angle jumps in range too, but its points stay on one line.
bool realJump(const EdgeImage& x, int ac, int ar, int dx, int dy) {
  const int pc = ac - dx, pr = ar - dy;
  if (!x.inside(pc, pr)) return true;
  const int a = x.img.pixel(ac, ar), b = x.img.pixel(ac + dx, ar + dy), ap = x.img.pixel(pc, pr);
  if (!x.img.filled(ap)) return true;
  const Eigen::Vector3d A = x.fg(a), B = x.fg(b), Ap = x.fg(ap);
  const Eigen::Vector3d u = A - Ap;
  const double len = u.norm();
  if (!(len > 1e-9)) return true;
  const Eigen::Vector3d uh = u / len, w = B - A;
  const double along = w.dot(uh);
  const double off = (w - along * uh).norm();
  return !(along > 0.0 && off < x.thr(x.img.min_range[a]));
}

// Depth jumps: the foreground side, 4-neighbourhood (one pixel thick). Nothing when switched off.
DepthJumps depthJumps(const EdgeImage& x, const cv::Mat& support) {
  const SphericalImage& img = x.img;
  DepthJumps out;
  out.mask = cv::Mat::zeros(x.H, x.W, CV_8U);
  out.toward_background.assign(static_cast<std::size_t>(x.W) * x.H, Eigen::Vector3f::Zero());
  if (!x.opt.depth.enabled) return out;
  tbb::parallel_for(tbb::blocked_range<int>(0, x.H), [&](const auto& r) {
    for (int row = r.begin(); row != r.end(); ++row)
      for (int col = 0; col < x.W; ++col) {
        const int p = img.pixel(col, row);
        if (!support.data[p]) continue;
        const double dp = img.min_range[p];
        bool jump = false, nearer = false;
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        const Eigen::Vector3d rp = x.fg(p).normalized();
        for (int k = 0; k < 4; ++k) {
          const int c = col + kDx[k], rr = row + kDy[k];
          if (!x.inside(c, rr)) continue;
          const int q = img.pixel(c, rr);
          if (!img.filled(q)) continue;
          const double dq = img.min_range[q];
          if (dq > dp + x.thr(dp) && realJump(x, col, row, kDx[k], kDy[k])) {
            jump = true;
            g += x.fg(q).normalized() - rp;
          } else if (dp > dq + x.thr(dq) && realJump(x, c, rr, -kDx[k], -kDy[k])) {
            nearer = true;
          }
        }
        if (jump && !nearer) {
          out.mask.data[p] = 255;
          out.toward_background[p] = g.cast<float>();
        }
      }
  });
  return out;
}

IntensityEdgePixels noIntensityEdges(const SphericalImage& img) {
  IntensityEdgePixels none;
  none.mask = cv::Mat::zeros(img.height, img.width, CV_8U);
  none.normal.assign(static_cast<std::size_t>(img.width) * img.height, Eigen::Vector3f::Zero());
  return none;
}

struct Chains {
  cv::Mat labels;          // CV_32S, 8-connected chains of edge pixels, 0: none
  std::size_t specks = 0;  // pixels dropped with short chains
};

// Clean lines: chains (8-connected) shorter than min_px pixels are specks, dropped from `mask` too.
Chains chainsWithoutSpecks(cv::Mat& mask, int min_px) {
  Chains out;
  cv::Mat stats, centroids;
  cv::connectedComponentsWithStats(mask, out.labels, stats, centroids, 8, CV_32S);
  for (int p = 0; p < mask.rows * mask.cols; ++p) {
    const int l = out.labels.ptr<int>()[p];
    if (l > 0 && stats.at<int>(l, cv::CC_STAT_AREA) < min_px) {
      mask.data[p] = 0;
      out.labels.ptr<int>()[p] = 0;
      ++out.specks;
    }
  }
  return out;
}

}  // namespace

SphericalEdgeResult extractSphericalEdges(const PointCloud& cloud, const SphericalEdgeOptions& opt,
                                          double min_range, double max_range) {
  opt.check();
  SphericalEdgeResult res;
  SphericalEdgeStats& st = res.stats;
  auto t0 = Clock::now();
  const SphericalImage img = buildSphericalImage(cloud, opt.image, min_range, max_range,
                                                 0.5 * opt.depth.jump_min, 0.5 * opt.depth.jump_relative);
  recordImage(img, &st);
  st.image_s = since(t0);
  const bool intensity = opt.intensity.enabled && cloud.hasIntensity();
  if (img.grid == ImageGrid::kRing && opt.ring.enabled) {
    t0 = Clock::now();
    res.points = ringGridEdges(img, opt, intensity, &st);
    st.points_s = since(t0);
    return res;
  }
  const EdgeImage x{img, opt, img.width, img.height};
  const cv::Mat support = edgeSupport(img, opt.border_margin_px);
  st.image_s = since(t0);

  t0 = Clock::now();
  DepthJumps depth = depthJumps(x, support);
  st.depth_pixels = static_cast<std::size_t>(cv::countNonZero(depth.mask));
  st.depth_s = since(t0);

  // Intensity edges: Canny, then planar and clear of depth edges (intensity_edge_pixels.hpp).
  t0 = Clock::now();
  IntensityEdgePixels inten =
      intensity ? findIntensityEdgePixels(img, support, depth.mask, opt.intensity, &st) : noIntensityEdges(img);
  st.intensity_s = since(t0);

  // Clean lines, then one 3D point per edge pixel (spherical_edge_points.hpp).
  t0 = Clock::now();
  const Chains depth_chains = chainsWithoutSpecks(depth.mask, opt.min_component_px);
  const Chains inten_chains = chainsWithoutSpecks(inten.mask, opt.min_component_px);
  st.speck_pixels += depth_chains.specks + inten_chains.specks;
  SphericalEdgePoints points = edgePointsOfChains(x, depth_chains.labels, inten_chains.labels, depth, inten);
  res.points = std::move(points.depth);
  st.depth_points = res.points.size();
  res.points.insert(res.points.end(), points.intensity.begin(), points.intensity.end());
  st.intensity_points = res.points.size() - st.depth_points;
  st.points_s = since(t0);
  return res;
}

}  // namespace mfcalib::calib
