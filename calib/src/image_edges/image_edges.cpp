// Image edges: Canny, component filter, distance transform (see image_edges.hpp).
#include "mfcalib/calib/image_edges/image_edges.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/error.hpp"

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

// Grey-level noise sigma by Immerkaer (1996): the 3x3 kernel [1 -2 1; -2 4 -2; 1 -2 1] cancels
// planes and linear ramps, so its response on the image is mostly noise; mean |response| times
// sqrt(pi/2)/6 is the sigma of white Gaussian noise. Edges inflate it a little, which only makes the
// thresholds more cautious.
double noiseSigma(const cv::Mat& grey) {
  if (grey.rows < 3 || grey.cols < 3) return 0.0;
  const cv::Mat k = (cv::Mat_<float>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat r;
  cv::filter2D(grey, r, CV_32F, k, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  const cv::Mat inner = cv::abs(r(cv::Rect(1, 1, grey.cols - 2, grey.rows - 2)));
  return std::sqrt(M_PI / 2.0) / 6.0 * cv::mean(inner)[0];
}

// 1-sigma of the Sobel x response (after the blur) to unit white noise: the L2 norm of the combined
// kernel, found by filtering an impulse the same way the image is filtered.
double gradientNoiseGain(double blur_sigma_px) {
  const int n = 2 * (static_cast<int>(std::ceil(4.0 * blur_sigma_px)) + 2) + 1;
  cv::Mat impulse = cv::Mat::zeros(n, n, CV_32F);
  impulse.at<float>(n / 2, n / 2) = 1.0f;
  cv::Mat b = impulse;
  if (blur_sigma_px > 0.0) cv::GaussianBlur(impulse, b, cv::Size(0, 0), blur_sigma_px);
  cv::Mat gx;
  cv::Sobel(b, gx, CV_32F, 1, 0, 3);
  return cv::norm(gx, cv::NORM_L2);
}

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
// The q-quantile of the L2 Sobel gradient magnitude over the image. Real photographs are textured
// (asphalt, foliage, compression blocks) far above their sensor noise: a threshold that only
// follows the noise outlines every grain of the road, and those edges attract matches anywhere.
double gradientQuantile(const cv::Mat& gx, const cv::Mat& gy, double q) {
  constexpr int kBins = 2048;  // magnitude of 8-bit Sobel 3x3 < 1443
  std::vector<std::size_t> hist(kBins, 0);
  const std::size_t n = static_cast<std::size_t>(gx.rows) * gx.cols;
  const float* x = gx.ptr<float>();
  const float* y = gy.ptr<float>();
  for (std::size_t i = 0; i < n; ++i)
    ++hist[std::min(kBins - 1, static_cast<int>(std::sqrt(x[i] * x[i] + y[i] * y[i])))];
  const std::size_t target = static_cast<std::size_t>(q * double(n));
  std::size_t run = 0;
  for (int b = 0; b < kBins; ++b)
    if ((run += hist[b]) > target) return b + 0.5;
  return kBins;
}
}  // namespace

ImageEdgeResult extractImageEdges(const Image8& image, const ImageEdgeOptions& options) {
  options.check();
  const auto t0 = std::chrono::steady_clock::now();
  if (image.width <= 0 || image.height <= 0 || image.data.empty()) throw Error("image edges: the image is empty");
  Image8 grey = toGrey(image);
  if (grey.channels != 1) throw Error("image edges: cannot convert the image to grey");
  cv::Mat src(grey.height, grey.width, CV_8U, grey.data.data());
  cv::Mat blurred;
  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(src, blurred, cv::Size(0, 0), options.blur_sigma_px);
  } else {
    blurred = src;
  }
  // The gradient of the blurred grey image, as Canny sees it: its texture quantile (the threshold's
  // floor) and the direction of every edge pixel (the coarse stage's direction test).
  cv::Mat bgx, bgy;
  cv::Sobel(blurred, bgx, CV_32F, 1, 0, 3);
  cv::Sobel(blurred, bgy, CV_32F, 0, 1, 3);
  ImageEdgeResult result;
  result.noise_sigma = noiseSigma(src);
  result.canny_low = options.canny_low;
  result.canny_high = options.canny_high;
  if (options.auto_thresholds) {
    // L2 magnitude of two independent components: its noise scale is the per-axis sigma.
    const double gradient_sigma = result.noise_sigma * gradientNoiseGain(options.blur_sigma_px);
    result.canny_high = std::max(options.min_canny_high, options.noise_factor * gradient_sigma);
    if (options.texture_factor > 0.0) {
      result.gradient_quantile = gradientQuantile(bgx, bgy, options.texture_quantile);
      result.canny_high = std::max(result.canny_high, options.texture_factor * result.gradient_quantile);
    }
    result.canny_low = options.low_ratio * result.canny_high;
  }
  cv::Mat edges;
  cv::Canny(blurred, edges, result.canny_low, result.canny_high, 3, options.l2_gradient);

  result.canny_pixels = static_cast<std::size_t>(cv::countNonZero(edges));
  // Small components are texture and noise, not structure: they attract matches without meaning.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(edges, labels, stats, centroids, 8, CV_32S);
  result.components = n > 0 ? static_cast<std::size_t>(n - 1) : 0;
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(std::max(n, 1)), 0);
  for (int c = 1; c < n; ++c) {
    if (stats.at<int>(c, cv::CC_STAT_AREA) >= options.min_component_px) keep[static_cast<std::size_t>(c)] = 1;
    else ++result.dropped_components;
  }
  ImageEdges& e = result.edges;
  e.width = grey.width;
  e.height = grey.height;
  e.mask.assign(static_cast<std::size_t>(e.width) * e.height, 0);
  cv::Mat gx, gy, mag;
  if (options.subpixel) {
    // Localise in linear light: an edge is where the irradiance is halfway, and the sRGB curve moves
    // the gradient peak of a blurred step toward the dark side (by 0.2-0.5 px on lit box edges).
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
    cv::Sobel(lin, gx, CV_32F, 1, 0, 3);
    cv::Sobel(lin, gy, CV_32F, 0, 1, 3);
    cv::magnitude(gx, gy, mag);
  }
  std::vector<Eigen::Vector2d> positions;
  for (int y = 0; y < e.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < e.width; ++x)
      if (row[x] > 0 && keep[static_cast<std::size_t>(row[x])]) {
        e.mask[static_cast<std::size_t>(y) * e.width + x] = 255;
        positions.push_back(options.subpixel ? subpixelPosition(gx, gy, mag, x, y) : Eigen::Vector2d(x, y));
        const Eigen::Vector2f g(bgx.at<float>(y, x), bgy.at<float>(y, x));
        e.normals.push_back(g.norm() > 0.f ? Eigen::Vector2f(g.normalized()) : Eigen::Vector2f::Zero());
      }
  }
  finish(e, &positions);
  // Nearest edge pixel of every pixel: each edge pixel is its own label (raster order = `pixels` order).
  if (!e.pixels.empty()) {
    cv::Mat mask(e.height, e.width, CV_8U, e.mask.data());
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
    e.nearest.resize(static_cast<std::size_t>(e.width) * e.height);
    for (int y = 0; y < e.height; ++y)
      for (int x = 0; x < e.width; ++x) {
        const int l = lab.at<int>(y, x);
        e.nearest[static_cast<std::size_t>(y) * e.width + x] =
            l >= 0 && static_cast<std::size_t>(l) < edge_of_label.size() ? edge_of_label[static_cast<std::size_t>(l)] : -1;
      }
  }
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace mfcalib::calib
