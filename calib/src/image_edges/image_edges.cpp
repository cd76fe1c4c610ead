// Image edges: Canny, component filter, distance transform (see image_edges.hpp).
#include "mfcalib/calib/image_edges/image_edges.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/error.hpp"
#include "image_edges/canny_thresholds.hpp"

namespace mfcalib::calib {

void ImageEdgeOptions::check() const {
  if (!(noise_factor > 0.0) || !(low_ratio > 0.0 && low_ratio <= 1.0) || !(min_canny_high > 0.0))
    throw Error("image edges: need noise_factor > 0, low_ratio in (0, 1], min_canny_high > 0");
  if (!(texture_quantile > 0.0 && texture_quantile < 1.0) || !(texture_factor >= 0.0))
    throw Error("image edges: need texture_quantile in (0, 1) and texture_factor >= 0");
  if (!(canny_low >= 0.0) || !(canny_high > 0.0) || canny_low > canny_high)
    throw Error("image edges: need 0 <= canny_low <= canny_high, canny_high > 0");
  if (!(blur_sigma_px >= 0.0) || blur_sigma_px > 20.0) throw Error("image edges: blur_sigma_px must be in [0, 20]");
  if (subpixel_blur_sigma_px > 20.0) throw Error("image edges: subpixel_blur_sigma_px must be at most 20 (or < 0: blur_sigma_px)");
  if (min_component_px < 0) throw Error("image edges: min_component_px must be >= 0");
}

float ImageEdges::distanceAt(double u, double v, float outside) const {
  const long x = std::lround(u), y = std::lround(v);
  if (x < 0 || y < 0 || x >= width || y >= height || distance.empty()) return outside;
  return distance[static_cast<std::size_t>(y) * width + x];
}

const Eigen::Vector2f* ImageEdges::nearestNormalAt(double u, double v) const {
  const long x = std::lround(u), y = std::lround(v);
  if (x < 0 || y < 0 || x >= width || y >= height || nearest.empty()) return nullptr;
  const std::int32_t k = nearest[static_cast<std::size_t>(y) * width + x];
  return k >= 0 ? &normals[static_cast<std::size_t>(k)] : nullptr;
}

namespace {

// Sub-pixel position of an edge pixel: along the gradient direction, a parabola through the gradient
// magnitude at -1, 0, +1 px (bilinear samples) has its maximum at offset t in [-0.5, 0.5]. Canny's
// pixel comes from the sRGB image at the detection's blur, whose peak can sit one pixel off the
// linear-light peak (next to a shading ramp); when a neighbour is higher, the fit moves there once.
Eigen::Vector2d subpixelPosition(const cv::Mat& gx, const cv::Mat& gy, const cv::Mat& mag, int x, int y) {
  const float ux = gx.at<float>(y, x), uy = gy.at<float>(y, x);
  const double norm = std::hypot(ux, uy);
  if (!(norm > 0.0) || x < 3 || y < 3 || x >= mag.cols - 4 || y >= mag.rows - 4) return {x, y};
  const double dx = ux / norm, dy = uy / norm;
  auto sample = [&](double u, double v) {
    const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
    const double fx = u - x0, fy = v - y0;
    const float* r0 = mag.ptr<float>(y0);
    const float* r1 = mag.ptr<float>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  };
  double c = 0.0;  // centre of the fit, px along the gradient
  double m0 = sample(x, y), mm = sample(x - dx, y - dy), mp = sample(x + dx, y + dy);
  if (mm > m0 && mm > mp) {
    c = -1.0;
    mp = m0;
    m0 = mm;
    mm = sample(x - 2 * dx, y - 2 * dy);
  } else if (mp > m0 && mp > mm) {
    c = 1.0;
    mm = m0;
    m0 = mp;
    mp = sample(x + 2 * dx, y + 2 * dy);
  }
  const double curvature = mm - 2.0 * m0 + mp;
  if (!(curvature < 0.0)) return {x, y};
  const double t = c + std::clamp(0.5 * (mm - mp) / curvature, -0.5, 0.5);
  return {x + t * dx, y + t * dy};
}

// Fills pixels (unless given), index and distance transform from a finished mask.
void finish(ImageEdges& e, const std::vector<Eigen::Vector2d>* positions = nullptr) {
  e.pixels.clear();
  if (positions) {
    e.pixels = *positions;
  } else {
    for (int y = 0; y < e.height; ++y)
      for (int x = 0; x < e.width; ++x)
        if (e.mask[static_cast<std::size_t>(y) * e.width + x]) e.pixels.emplace_back(x, y);
  }
  e.index.build(e.pixels, e.width, e.height);
  e.distance.assign(static_cast<std::size_t>(e.width) * e.height, 0.0f);
  cv::Mat mask(e.height, e.width, CV_8U, e.mask.data());
  cv::Mat inverted = (mask == 0);  // distanceTransform measures the distance to the nearest zero
  cv::Mat dist(e.height, e.width, CV_32F, e.distance.data());
  if (e.pixels.empty()) {
    dist.setTo(static_cast<float>(e.width + e.height));
  } else {
    cv::distanceTransform(inverted, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  }
}

}  // namespace

ImageEdges imageEdgesFromMask(int width, int height, const std::vector<std::uint8_t>& mask) {
  if (width <= 0 || height <= 0 || mask.size() != static_cast<std::size_t>(width) * height)
    throw Error("image edges: mask size does not match width x height");
  ImageEdges e;
  e.width = width;
  e.height = height;
  e.mask.resize(mask.size());
  for (std::size_t i = 0; i < mask.size(); ++i) e.mask[i] = mask[i] ? 255 : 0;
  finish(e);
  return e;
}

namespace {
// Gaussian blur before Canny (none at sigma 0).
cv::Mat blurred(const cv::Mat& src, double sigma) {
  cv::Mat out;
  if (sigma > 0.0) {
    cv::GaussianBlur(src, out, cv::Size(0, 0), sigma);
  } else {
    out = src;
  }
  return out;
}

struct Components {
  cv::Mat labels;                  // CV_32S, 8-connected components of the Canny pixels
  std::vector<std::uint8_t> keep;  // per label
  std::size_t count = 0, dropped = 0;
};

// Small components are texture and noise, not structure: they attract matches without meaning.
Components keptComponents(const cv::Mat& edges, int min_component_px) {
  Components c;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(edges, c.labels, stats, centroids, 8, CV_32S);
  c.count = n > 0 ? static_cast<std::size_t>(n - 1) : 0;
  c.keep.assign(static_cast<std::size_t>(std::max(n, 1)), 0);
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) >= min_component_px) c.keep[static_cast<std::size_t>(l)] = 1;
    else ++c.dropped;
  }
  return c;
}

struct Gradient {
  cv::Mat gx, gy, mag;  // CV_32F
};

// Localise in linear light: an edge is where the irradiance is halfway, and the sRGB curve moves
// the gradient peak of a blurred step toward the dark side (by 0.2-0.5 px on lit box edges).
Gradient linearLightGradient(const cv::Mat& src, const ImageEdgeOptions& options) {
  cv::Mat lin;
  if (options.srgb_input) {
    cv::Mat lut(1, 256, CV_32F);
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      lut.at<float>(0, i) = static_cast<float>(255.0 * (c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4)));
    }
    cv::LUT(src, lut, lin);
  } else {
    src.convertTo(lin, CV_32F);
  }
  const double sigma = options.subpixel_blur_sigma_px >= 0.0 ? options.subpixel_blur_sigma_px : options.blur_sigma_px;
  if (sigma > 0.0) cv::GaussianBlur(lin, lin, cv::Size(0, 0), sigma);
  Gradient g;
  cv::Sobel(lin, g.gx, CV_32F, 1, 0, 3);
  cv::Sobel(lin, g.gy, CV_32F, 0, 1, 3);
  cv::magnitude(g.gx, g.gy, g.mag);
  return g;
}

struct EdgePixels {
  std::vector<std::uint8_t> mask;           // width*height, 255 on edge pixels
  std::vector<Eigen::Vector2d> positions;   // raster order
  std::vector<Eigen::Vector2f> normals;     // aligned with positions
};

// The kept components' pixels in raster order: the mask, the positions (sub-pixel with `subpixel`)
// and the unit gradients of the blurred grey image (bgx, bgy), normal to the edge.
EdgePixels keptEdgePixels(const Components& c, const Gradient* subpixel, const cv::Mat& bgx, const cv::Mat& bgy) {
  const int width = c.labels.cols, height = c.labels.rows;
  EdgePixels out;
  out.mask.assign(static_cast<std::size_t>(width) * height, 0);
  for (int y = 0; y < height; ++y) {
    const int* row = c.labels.ptr<int>(y);
    for (int x = 0; x < width; ++x)
      if (row[x] > 0 && c.keep[static_cast<std::size_t>(row[x])]) {
        out.mask[static_cast<std::size_t>(y) * width + x] = 255;
        out.positions.push_back(subpixel ? subpixelPosition(subpixel->gx, subpixel->gy, subpixel->mag, x, y)
                                         : Eigen::Vector2d(x, y));
        const Eigen::Vector2f g(bgx.at<float>(y, x), bgy.at<float>(y, x));
        out.normals.push_back(g.norm() > 0.f ? Eigen::Vector2f(g.normalized()) : Eigen::Vector2f::Zero());
      }
  }
  return out;
}

// Nearest edge pixel of every pixel: each edge pixel is its own label (raster order = `pixels` order).
std::vector<std::int32_t> nearestEdgePixel(const ImageEdges& e) {
  if (e.pixels.empty()) return {};
  const cv::Mat mask(e.height, e.width, CV_8U, const_cast<std::uint8_t*>(e.mask.data()));  // read only
  cv::Mat inverted = (mask == 0), approx, lab;
  cv::distanceTransform(inverted, approx, lab, cv::DIST_L2, 5, cv::DIST_LABEL_PIXEL);
  // DIST_LABEL_PIXEL gives every zero (edge) pixel its own label in 1..number of edge pixels.
  std::vector<std::int32_t> edge_of_label(e.pixels.size() + 1, -1);
  std::int32_t k = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x)
      if (e.mask[static_cast<std::size_t>(y) * e.width + x]) {
        const int l = lab.at<int>(y, x);
        if (l >= 0 && static_cast<std::size_t>(l) < edge_of_label.size()) edge_of_label[static_cast<std::size_t>(l)] = k;
        ++k;
      }
  std::vector<std::int32_t> nearest(static_cast<std::size_t>(e.width) * e.height);
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      const int l = lab.at<int>(y, x);
      nearest[static_cast<std::size_t>(y) * e.width + x] =
          l >= 0 && static_cast<std::size_t>(l) < edge_of_label.size() ? edge_of_label[static_cast<std::size_t>(l)] : -1;
    }
  return nearest;
}

}  // namespace

ImageEdgeResult extractImageEdges(const Image8& image, const ImageEdgeOptions& options) {
  options.check();
  const auto t0 = std::chrono::steady_clock::now();
  if (image.width <= 0 || image.height <= 0 || image.data.empty()) throw Error("image edges: the image is empty");
  Image8 grey = toGrey(image);
  if (grey.channels != 1) throw Error("image edges: cannot convert the image to grey");
  cv::Mat src(grey.height, grey.width, CV_8U, grey.data.data());
  const cv::Mat blur = blurred(src, options.blur_sigma_px);
  // The gradient of the blurred grey image, as Canny sees it: its texture quantile (the threshold's
  // floor) and the direction of every edge pixel (the coarse stage's direction test).
  cv::Mat bgx, bgy;
  cv::Sobel(blur, bgx, CV_32F, 1, 0, 3);
  cv::Sobel(blur, bgy, CV_32F, 0, 1, 3);
  ImageEdgeResult result;
  const CannyThresholds t = cannyThresholds(src, bgx, bgy, options);
  result.noise_sigma = t.noise_sigma;
  result.gradient_quantile = t.gradient_quantile;
  result.canny_low = t.low;
  result.canny_high = t.high;
  cv::Mat edges;
  cv::Canny(blur, edges, result.canny_low, result.canny_high, 3, options.l2_gradient);
  result.canny_pixels = static_cast<std::size_t>(cv::countNonZero(edges));

  const Components components = keptComponents(edges, options.min_component_px);
  result.components = components.count;
  result.dropped_components = components.dropped;
  ImageEdges& e = result.edges;
  e.width = grey.width;
  e.height = grey.height;
  std::optional<Gradient> linear;
  if (options.subpixel) linear = linearLightGradient(src, options);
  EdgePixels kept = keptEdgePixels(components, linear ? &*linear : nullptr, bgx, bgy);
  e.mask = std::move(kept.mask);
  e.normals = std::move(kept.normals);
  finish(e, &kept.positions);
  e.nearest = nearestEdgePixel(e);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace mfcalib::calib
