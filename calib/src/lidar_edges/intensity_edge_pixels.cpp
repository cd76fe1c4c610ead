// Intensity-edge pixels of the spherical image (see intensity_edge_pixels.hpp).
#include "lidar_edges/intensity_edge_pixels.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "mfcalib/calib/lidar_edges/ground_plane.hpp"
#include "lidar_edges/pca.hpp"

namespace mfcalib::calib {

IntensityEdgePixels findIntensityEdgePixels(const SphericalImage& img, const cv::Mat& support, const cv::Mat& depth_mask,
                                            const IntensityEdgeOptions& o, SphericalEdgeStats* st) {
  const int W = img.width, H = img.height, npix = W * H;
  IntensityEdgePixels out;
  out.mask = cv::Mat::zeros(H, W, CV_8U);
  out.normal.assign(static_cast<std::size_t>(npix), Eigen::Vector3f::Zero());
  const auto inside = [&](int c, int r) { return c >= 0 && r >= 0 && c < W && r < H; };
  const auto fg = [&](int p) { return Eigen::Vector3d(img.fg_centroid[p].cast<double>()); };
  float imax = 0.f;
  for (int p = 0; p < npix; ++p) imax = std::max(imax, img.intensity[p]);
  const float scale = imax <= 1.0f ? 255.f : 1.f;  // normalised intensities -> 0..255
  cv::Mat I(H, W, CV_32F), M(H, W, CV_32F);
  for (int p = 0; p < npix; ++p) {
    I.ptr<float>()[p] = img.filled(p) ? img.intensity[p] * scale : 0.f;
    M.ptr<float>()[p] = img.filled(p) ? 1.f : 0.f;
  }
  // Hole filling (the mean of the filled neighbours, so that Canny does not outline holes),
  // blur and Canny on an intensity image.
  cv::Mat Ms;  // the filled pixels' count around each pixel: the same for every intensity image
  cv::boxFilter(M, Ms, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), false);
  const auto cannyOf = [&](const cv::Mat& In) {
    cv::Mat Is;
    cv::boxFilter(In, Is, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), false);
    cv::Mat I8(H, W, CV_8U);
    for (int p = 0; p < npix; ++p) {
      const float v = img.filled(p) ? In.ptr<float>()[p]
                      : Ms.ptr<float>()[p] > 0.f ? Is.ptr<float>()[p] / Ms.ptr<float>()[p] : 0.f;
      I8.data[p] = cv::saturate_cast<std::uint8_t>(v);
    }
    if (o.blur_sigma_px > 0.0)
      cv::GaussianBlur(I8, I8, cv::Size(0, 0), o.blur_sigma_px);
    cv::Mat edges;
    cv::Canny(I8, edges, o.canny_low, o.canny_high, 3, true);
    return edges;
  };
  cv::Mat canny = cannyOf(I);
  if (o.incidence_compensation) {
    const GroundPlane ground = findGroundPlane(img, o.ground);
    st->ground_found = ground.found;
    st->ground_inlier_fraction = ground.inlier_fraction;
    if (ground.found) {
      // Edges of the uncompensated image (within a pixel) are `primary`; those the division
      // adds (paint and tiles seen at grazing incidence) are many, periodic and weakly
      // localised, and only refine a pose found without them (calibrator.hpp).
      cv::dilate(canny, out.primary, cv::Mat::ones(3, 3, CV_8U));
      const std::vector<std::uint8_t> on_ground = groundPixels(img, ground, o.ground);
      divideByGroundIncidence(img, ground, on_ground, o.min_cos_incidence, I.ptr<float>());
      canny = cannyOf(I);
      const int gc = o.ground_border_clearance_px;
      if (gc >= 0) {
        std::vector<std::uint8_t> border = groundBorder(img, on_ground);
        cv::Mat near_border(H, W, CV_8U, border.data());
        cv::dilate(near_border, near_border, cv::Mat::ones(2 * gc + 1, 2 * gc + 1, CV_8U));
        for (int p = 0; p < npix; ++p)
          if (canny.data[p] && near_border.data[p] && !out.primary.data[p]) {
            canny.data[p] = 0;
            ++st->intensity_rejected_ground_border;
          }
      }
    }
  }
  cv::Mat near_depth;
  const int cl = o.depth_edge_clearance_px;
  cv::dilate(depth_mask, near_depth, cv::Mat::ones(2 * cl + 1, 2 * cl + 1, CV_8U));
  std::vector<std::size_t> canny_row(H, 0), rej_d(H, 0), rej_p(H, 0);
  tbb::enumerable_thread_specific<std::vector<Eigen::Vector3d>> bufs;
  const int w = o.planar_window_px;
  tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const auto& r) {
    auto& pts = bufs.local();
    for (int row = r.begin(); row != r.end(); ++row)
      for (int col = 0; col < W; ++col) {
        const int p = img.pixel(col, row);
        if (!canny.data[p] || !support.data[p]) continue;
        ++canny_row[row];
        if (near_depth.data[p]) { ++rej_d[row]; continue; }
        pts.clear();
        for (int dy = -w; dy <= w; ++dy)
          for (int dx = -w; dx <= w; ++dx) {
            if (!inside(col + dx, row + dy)) continue;
            const int q = img.pixel(col + dx, row + dy);
            if (img.filled(q)) pts.push_back(fg(q));
          }
        Pca pc;
        const double d = img.min_range[p];
        const double tol = std::max(o.planar_rms, o.planar_rms_relative * d);
        if (!pca(pts, pc) || pc.n < 6 || std::sqrt(pc.ev(0)) > tol || pc.ev(1) < 4.0 * pc.ev(0)) {
          ++rej_p[row];
          continue;
        }
        Eigen::Vector3d nrm = pc.axis0;
        if (nrm.dot(pc.mean) > 0.0) nrm = -nrm;
        out.mask.data[p] = 255;
        out.normal[p] = nrm.cast<float>();
      }
  });
  for (int r = 0; r < H; ++r) {
    st->canny_pixels += canny_row[r];
    st->intensity_rejected_depth += rej_d[r];
    st->intensity_rejected_nonplanar += rej_p[r];
  }
  return out;
}

}  // namespace mfcalib::calib
