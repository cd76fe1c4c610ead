// Depth-discontinuous and intensity edges from the spherical image (spherical_edges.hpp).
#include "mfcalib/calib/lidar_edges/spherical_edges.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/error.hpp"
#include "lidar_edges/intensity_edge_pixels.hpp"
#include "lidar_edges/pca.hpp"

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
// two sides do not overlap it is the gap between them, as before. `side` holds (angle, +1 fg /
// -1 bg); among equally good boundaries the middle of their span is taken. The result stays
// within `limit` of `fallback` (corners, where "beyond" is not one direction).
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

struct Ctx {
  const PointCloud& cloud;
  const SphericalImage& img;
  const SphericalEdgeOptions& opt;
  int W, H;
  double thr(double d) const { return std::max(opt.depth.jump_min, opt.depth.jump_relative * d); }
  bool inside(int c, int r) const { return c >= 0 && r >= 0 && c < W && r < H; }
  Eigen::Vector3d fg(int p) const { return img.fg_centroid[p].cast<double>(); }
};

// Is the step from the nearer pixel a to the farther pixel b (adjacent, along (dx, dy)) a real
// depth jump? Not when b continues the surface through a' (the pixel before a) and a: a slanted
// plane seen at a grazing angle jumps in range too, but its points stay on one line.
bool realJump(const Ctx& x, int ac, int ar, int dx, int dy) {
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

}  // namespace

SphericalEdgeResult extractSphericalEdges(const PointCloud& cloud, const SphericalEdgeOptions& opt,
                                          double min_range, double max_range) {
  opt.check();
  SphericalEdgeResult res;
  SphericalEdgeStats& st = res.stats;
  auto t0 = Clock::now();
  const SphericalImage img = buildSphericalImage(cloud, opt.image, min_range, max_range,
                                                 0.5 * opt.depth.jump_min, 0.5 * opt.depth.jump_relative);
  const int W = img.width, H = img.height, npix = W * H;
  st.grid = img.grid;
  st.rings_estimated = img.rings_estimated;
  st.width = W;
  st.height = H;
  st.points_mapped = img.points_mapped;
  st.filled_pixels = img.filled_pixels;
  st.image_s = since(t0);
  if (img.grid == ImageGrid::kRing && opt.ring.enabled) {
    t0 = Clock::now();
    RingEdgeStats rs;
    res.points = extractRingEdges(img, opt.ring, opt.depth.enabled,
                                  opt.intensity.enabled && cloud.hasIntensity(), &rs);
    st.depth_pixels = rs.depth_candidates;
    st.depth_dropouts = rs.depth_dropout_candidates;
    st.canny_pixels = rs.paint_candidates;
    st.depth_points = rs.depth_points;
    st.intensity_points = rs.paint_points;
    st.points_s = since(t0);
    return res;
  }
  const Ctx x{cloud, img, opt, W, H};

  // Support: filled pixels (single holes closed), away from empty regions and the image border.
  cv::Mat filled(H, W, CV_8U);
  for (int p = 0; p < npix; ++p) filled.data[p] = img.filled(p) ? 255 : 0;
  cv::Mat support;
  cv::morphologyEx(filled, support, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8U));
  const int mh = opt.border_margin_px;
  const int mv = img.grid == ImageGrid::kRing ? std::min(mh, 1) : mh;
  if (mh > 0 || mv > 0)
    cv::erode(support, support, cv::Mat::ones(2 * mv + 1, 2 * mh + 1, CV_8U), cv::Point(-1, -1), 1,
              cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::bitwise_and(support, filled, support);
  st.image_s = since(t0);

  // --- Depth jumps: foreground side, 4-neighbourhood (one pixel thick).
  t0 = Clock::now();
  cv::Mat depth_mask = cv::Mat::zeros(H, W, CV_8U);
  std::vector<Eigen::Vector3f> grad(npix, Eigen::Vector3f::Zero());  // toward the background
  if (opt.depth.enabled) {
    tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const auto& r) {
      for (int row = r.begin(); row != r.end(); ++row)
        for (int col = 0; col < W; ++col) {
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
            depth_mask.data[p] = 255;
            grad[p] = g.cast<float>();
          }
        }
    });
  }
  st.depth_pixels = static_cast<std::size_t>(cv::countNonZero(depth_mask));
  st.depth_s = since(t0);

  // --- Intensity edges: Canny, then planar and clear of depth edges (intensity_edge_pixels.hpp).
  t0 = Clock::now();
  IntensityEdgePixels inten;
  if (opt.intensity.enabled && cloud.hasIntensity()) {
    inten = findIntensityEdgePixels(img, support, depth_mask, opt.intensity, &st);
  } else {
    inten.mask = cv::Mat::zeros(H, W, CV_8U);
    inten.normal.assign(static_cast<std::size_t>(npix), Eigen::Vector3f::Zero());
  }
  cv::Mat& inten_mask = inten.mask;
  const cv::Mat& inten_primary = inten.primary;
  const std::vector<Eigen::Vector3f>& inten_normal = inten.normal;
  st.intensity_s = since(t0);

  // --- Clean lines: drop short chains (8-connected), then 3D points per pixel.
  t0 = Clock::now();
  cv::Mat labels[2];
  cv::Mat* masks[2] = {&depth_mask, &inten_mask};
  for (int k = 0; k < 2; ++k) {
    cv::Mat stats, centroids;
    const int nl = cv::connectedComponentsWithStats(*masks[k], labels[k], stats, centroids, 8, CV_32S);
    for (int p = 0; p < npix; ++p) {
      const int l = labels[k].ptr<int>()[p];
      if (l > 0 && stats.at<int>(l, cv::CC_STAT_AREA) < opt.min_component_px) {
        masks[k]->data[p] = 0;
        labels[k].ptr<int>()[p] = 0;
        ++st.speck_pixels;
      }
    }
    (void)nl;
  }

  struct RowOut {
    std::vector<LidarEdgePoint> depth, inten;
  };
  std::vector<RowOut> rows(H);
  struct Buf {
    std::vector<Eigen::Vector3d> pts;
    std::vector<std::pair<double, std::uint32_t>> proj;
    std::vector<float> fg_int;
    std::vector<std::pair<double, int>> side;  // (angle along out, +1 fg / -1 bg) near the edge
  };
  tbb::enumerable_thread_specific<Buf> bufs2;
  const int tw = opt.tangent_window_px, nw = opt.depth.normal_window_px;
  tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const auto& r) {
    Buf& b = bufs2.local();
    for (int row = r.begin(); row != r.end(); ++row)
      for (int col = 0; col < W; ++col) {
        const int p = img.pixel(col, row);
        for (int k = 0; k < 2; ++k) {
          const int label = labels[k].ptr<int>()[p];
          if (label == 0) continue;
          // Tangent: principal axis of the same chain's pixels nearby.
          b.pts.clear();
          for (int dy = -tw; dy <= tw; ++dy)
            for (int dx = -tw; dx <= tw; ++dx)
              if (x.inside(col + dx, row + dy) &&
                  labels[k].ptr<int>()[img.pixel(col + dx, row + dy)] == label)
                b.pts.push_back(x.fg(img.pixel(col + dx, row + dy)));
          Pca pc;
          Eigen::Vector3d tangent = Eigen::Vector3d::Zero();
          if (pca(b.pts, pc) && pc.ev(2) > 4.0 * pc.ev(1)) tangent = canonicalSign(pc.axis2);
          const Eigen::Vector3d ray = x.fg(p).normalized();
          LidarEdgePoint e;
          e.direction = tangent;
          if (k == 1) {
            e.type = EdgeType::kIntensity;
            e.point = x.fg(p);
            e.normal = inten_normal[p].cast<double>();
            e.intensity = img.intensity[p];
            e.range = e.point.norm();
            e.primary = inten_primary.empty() || inten_primary.data[p] != 0;
            rows[row].inten.push_back(e);
            continue;
          }
          e.type = EdgeType::kDepthDiscontinuous;
          // Outward: perpendicular to the ray and to the edge, toward the background.
          const Eigen::Vector3d g = grad[p].cast<double>();
          Eigen::Vector3d out = ray.cross(tangent);
          if (out.norm() > 0.1) {
            out.normalize();
            if (out.dot(g) < 0.0) out = -out;
          } else {
            out = g - g.dot(ray) * ray;
            if (out.norm() < 1e-12) continue;
            out.normalize();
          }
          e.outward = out;
          // Position. The foreground points of the edge pixel reach only up to the last pulse that
          // still hit the foreground, the background's nearest points start at the next pulse: the
          // (inflated) edge lies between them. At ~1 point per 0.1 deg pixel (30 s of Avia) the
          // outermost point alone sits half a point spacing inside, the bias the midpoint removes.
          const double d = img.min_range[p];
          const float lim = static_cast<float>(d + 0.5 * x.thr(d));
          const float bg_lim = static_cast<float>(d + x.thr(d));
          b.proj.clear();
          for (std::uint32_t q = img.offsets[p]; q < img.offsets[p + 1]; ++q)
            if (img.slot_range[q] <= lim) b.proj.push_back({img.slot_point[q].cast<double>().dot(out), q});
          if (b.proj.empty()) continue;
          const std::size_t m = std::min<std::size_t>(b.proj.size(), opt.depth.outermost_points);
          std::partial_sort(b.proj.begin(), b.proj.begin() + static_cast<std::ptrdiff_t>(m), b.proj.end(),
                            [](const auto& a, const auto& c) {
                              return a.first != c.first ? a.first > c.first : a.second < c.second;
                            });
          Eigen::Vector3d pos = Eigen::Vector3d::Zero();
          double isum = 0.0;
          for (std::size_t j = 0; j < m; ++j) {
            pos += img.slot_point[b.proj[j].second].cast<double>();
            isum += img.slot_intensity[b.proj[j].second];
          }
          pos /= double(m);
          // Angular position along `out` (radians, small angles) of the outermost foreground point
          // and of the nearest background point beyond it in the 3x3 neighbourhood.
          const Eigen::Vector3d outer = img.slot_point[b.proj[0].second].cast<double>();
          const double a_fg = outer.normalized().dot(out);
          double a_bg = INFINITY, bg_range_sum = 0.0, bg_int_sum = 0.0;
          int bg_pixels = 0;
          b.side.clear();
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (!x.inside(col + dx, row + dy)) continue;
              const int q = img.pixel(col + dx, row + dy);
              if (!img.filled(q)) continue;
              for (std::uint32_t s = img.offsets[q]; s < img.offsets[q + 1]; ++s) {
                const bool fg = std::abs(img.slot_range[s] - d) <= 0.5 * x.thr(d);
                if (!fg && img.slot_range[s] <= bg_lim) continue;
                const double a = img.slot_point[s].cast<double>().normalized().dot(out);
                if (opt.depth.overlap_boundary) b.side.push_back({a, fg ? 1 : -1});
                if (!fg && a > a_fg) a_bg = std::min(a_bg, a);
              }
              if (q != p && img.min_range[q] > bg_lim) {
                bg_range_sum += img.median_range[q];
                bg_int_sum += img.intensity[q];
                ++bg_pixels;
              }
            }
          const double pixel_rad = std::max(img.res_az, img.res_el);
          if (opt.depth.midpoint && std::isfinite(a_bg) && a_bg - a_fg < 2.0 * pixel_rad) {
            // The mean outermost point moved out to the midpoint, perpendicular to its ray.
            double a_edge = a_fg + 0.5 * (a_bg - a_fg);
            if (opt.depth.overlap_boundary) a_edge = separatingBoundary(b.side, a_edge, pixel_rad);
            const double shift = a_edge - pos.normalized().dot(out);
            pos += out * (shift * pos.norm());
          }
          if (bg_pixels > 0) {
            e.bg_range = bg_range_sum / bg_pixels;
            e.bg_intensity = bg_int_sum / bg_pixels;
          }
          e.point = pos;
          e.intensity = isum / double(m);
          e.range = e.point.norm();
          // Perpendicular to the ray of the point itself (not only of the pixel's centroid).
          const Eigen::Vector3d ray_e = e.point / std::max(e.range, 1e-12);
          e.outward = (out - out.dot(ray_e) * ray_e).normalized();
          // Normal of the foreground surface: PCA of the nearby pixels at about the same range.
          // The foreground's whole-footprint intensity (what the echo model needs) is the 90th
          // percentile of the intensities of their points at the foreground's range: a pixel's mean
          // would mix in the background points it also holds, and most points near the edge saw
          // only part of the footprint (measured on the beam scene's top board at 14 m: pixel means
          // gave 30, the upper quartile 50, the 90th percentile 68, for a board whose points away
          // from the edge read 126; with the means the correction fell 1.5 px short).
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
                    if (std::abs(img.slot_range[sl] - d) < x.thr(d)) b.fg_int.push_back(img.slot_intensity[sl]);
              }
            }
          if (!b.fg_int.empty()) {
            const auto qi = b.fg_int.begin() + static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(b.fg_int.size() - 1));
            std::nth_element(b.fg_int.begin(), qi, b.fg_int.end());
            e.fg_intensity = *qi;
          } else {
            e.fg_intensity = e.intensity;
          }
          const double tol = std::max(opt.depth.planar_rms, opt.depth.planar_rms_relative * d);
          if (pca(b.pts, pc) && pc.n >= 6 && std::sqrt(pc.ev(0)) < tol && pc.ev(1) > 4.0 * pc.ev(0)) {
            e.normal = pc.axis0.dot(pc.mean) > 0.0 ? Eigen::Vector3d(-pc.axis0) : pc.axis0;
          }
          rows[row].depth.push_back(e);
        }
      }
  });
  for (const auto& r : rows) res.points.insert(res.points.end(), r.depth.begin(), r.depth.end());
  st.depth_points = res.points.size();
  for (const auto& r : rows) res.points.insert(res.points.end(), r.inten.begin(), r.inten.end());
  st.intensity_points = res.points.size() - st.depth_points;
  st.points_s = since(t0);
  return res;
}

}  // namespace mfcalib::calib
