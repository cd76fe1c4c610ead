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

namespace {

// The filled pixels' mean intensities on 0-255 (normalised intensities scaled up), 0 elsewhere.
cv::Mat intensityImage(const SphericalImage& img) {
  const int npix = img.width * img.height;
  float imax = 0.f;
  for (int p = 0; p < npix; ++p) imax = std::max(imax, img.intensity[p]);
  const float scale = imax <= 1.0f ? 255.f : 1.f;  // normalised intensities -> 0..255
  cv::Mat I(img.height, img.width, CV_32F);
  for (int p = 0; p < npix; ++p) I.ptr<float>()[p] = img.filled(p) ? img.intensity[p] * scale : 0.f;
  return I;
}

// The filled pixels' count around each pixel (5x5): the same for every intensity image.
cv::Mat filledAround(const SphericalImage& img) {
  const int npix = img.width * img.height;
  cv::Mat M(img.height, img.width, CV_32F);
  for (int p = 0; p < npix; ++p) M.ptr<float>()[p] = img.filled(p) ? 1.f : 0.f;
  cv::Mat Ms;
  cv::boxFilter(M, Ms, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), false);
  return Ms;
}

// Hole filling (the mean of the filled neighbours, so that Canny does not outline holes),
// blur and Canny on an intensity image.
cv::Mat cannyOf(const SphericalImage& img, const cv::Mat& In, const cv::Mat& Ms, const IntensityEdgeOptions& o) {
  const int npix = img.width * img.height;
  cv::Mat Is;
  cv::boxFilter(In, Is, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), false);
  cv::Mat I8(img.height, img.width, CV_8U);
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
}

struct CannyPixels {
  cv::Mat canny;    // CV_8U
  cv::Mat primary;  // empty: every edge is primary
};

// With a ground plane found, Canny on the intensities divided by the ground's incidence
// (ground_plane.hpp) replaces the plain one. Edges of the uncompensated image (within a pixel) are
// `primary`; those the division adds (paint and tiles seen at grazing incidence) are many, periodic
// and weakly localised, and only refine a pose found without them (calibrator.hpp). Those are
// dropped near the ground's border, where the division itself makes a step.
CannyPixels groundCompensated(const SphericalImage& img, cv::Mat I, const cv::Mat& Ms, cv::Mat canny,
                              const IntensityEdgeOptions& o, SphericalEdgeStats* st) {
  const int npix = img.width * img.height;
  CannyPixels out;
  const GroundPlane ground = findGroundPlane(img, o.ground);
  st->ground_found = ground.found;
  st->ground_inlier_fraction = ground.inlier_fraction;
  if (!ground.found) {
    out.canny = canny;
    return out;
  }
  cv::dilate(canny, out.primary, cv::Mat::ones(3, 3, CV_8U));
  const std::vector<std::uint8_t> on_ground = groundPixels(img, ground, o.ground);
  divideByGroundIncidence(img, ground, on_ground, o.min_cos_incidence, I.ptr<float>());
  out.canny = cannyOf(img, I, Ms, o);
  const int gc = o.ground_border_clearance_px;
  if (gc >= 0) {
    std::vector<std::uint8_t> border = groundBorder(img, on_ground);
    cv::Mat near_border(img.height, img.width, CV_8U, border.data());
    cv::dilate(near_border, near_border, cv::Mat::ones(2 * gc + 1, 2 * gc + 1, CV_8U));
    for (int p = 0; p < npix; ++p)
      if (out.canny.data[p] && near_border.data[p] && !out.primary.data[p]) {
        out.canny.data[p] = 0;
        ++st->intensity_rejected_ground_border;
      }
  }
  return out;
}

// The Canny pixels on the support, clear of depth edges and with a planar neighbourhood (PCA of
// the foreground centroids), with that plane's normal.
IntensityEdgePixels planarEdgePixels(const SphericalImage& img, const CannyPixels& c, const cv::Mat& support,
                                     const cv::Mat& depth_mask, const IntensityEdgeOptions& o, SphericalEdgeStats* st) {
  const int W = img.width, H = img.height, npix = W * H;
  IntensityEdgePixels out;
  out.mask = cv::Mat::zeros(H, W, CV_8U);
  out.primary = c.primary;
  out.normal.assign(static_cast<std::size_t>(npix), Eigen::Vector3f::Zero());
  const auto inside = [&](int col, int row) { return col >= 0 && row >= 0 && col < W && row < H; };
  const auto fg = [&](int p) { return Eigen::Vector3d(img.fg_centroid[p].cast<double>()); };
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
        if (!c.canny.data[p] || !support.data[p]) continue;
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

}  // namespace

IntensityEdgePixels findIntensityEdgePixels(const SphericalImage& img, const cv::Mat& support, const cv::Mat& depth_mask,
                                            const IntensityEdgeOptions& o, SphericalEdgeStats* st) {
  const cv::Mat I = intensityImage(img);
  const cv::Mat Ms = filledAround(img);
  CannyPixels c{cannyOf(img, I, Ms, o), cv::Mat()};
  if (o.incidence_compensation) c = groundCompensated(img, I.clone(), Ms, c.canny, o, st);
  return planarEdgePixels(img, c, support, depth_mask, o, st);
}

}  // namespace mfcalib::calib
