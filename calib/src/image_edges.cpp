// Image edges: Canny, component filter, distance transform (see image_edges.hpp).
#include "mfcalib/calib/image_edges.hpp"

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void ImageEdgeOptions::check() const {
  if (!(canny_low >= 0.0) || !(canny_high > 0.0) || canny_low > canny_high)
    throw Error("image edges: need 0 <= canny_low <= canny_high, canny_high > 0");
  if (!(blur_sigma_px >= 0.0) || blur_sigma_px > 20.0) throw Error("image edges: blur_sigma_px must be in [0, 20]");
  if (min_component_px < 0) throw Error("image edges: min_component_px must be >= 0");
}

float ImageEdges::distanceAt(double u, double v, float outside) const {
  const long x = std::lround(u), y = std::lround(v);
  if (x < 0 || y < 0 || x >= width || y >= height || distance.empty()) return outside;
  return distance[static_cast<std::size_t>(y) * width + x];
}

namespace {

// Fills pixels, index and distance transform from a finished mask.
void finish(ImageEdges& e) {
  e.pixels.clear();
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x)
      if (e.mask[static_cast<std::size_t>(y) * e.width + x]) e.pixels.emplace_back(x, y);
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
  cv::Mat edges;
  cv::Canny(blurred, edges, options.canny_low, options.canny_high, 3, options.l2_gradient);

  ImageEdgeResult result;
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
  for (int y = 0; y < e.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < e.width; ++x)
      if (row[x] > 0 && keep[static_cast<std::size_t>(row[x])]) e.mask[static_cast<std::size_t>(y) * e.width + x] = 255;
  }
  finish(e);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace mfcalib::calib
