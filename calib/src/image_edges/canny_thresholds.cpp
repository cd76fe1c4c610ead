// The Canny thresholds of the image edges (canny_thresholds.hpp).
#include "image_edges/canny_thresholds.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>
#include <opencv2/imgproc.hpp>

namespace mfcalib::calib {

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

// Fixed, or from the image's noise (and its texture, when texture_factor > 0).
CannyThresholds cannyThresholds(const cv::Mat& src, const cv::Mat& bgx, const cv::Mat& bgy, const ImageEdgeOptions& options) {
  CannyThresholds t;
  t.noise_sigma = noiseSigma(src);
  t.low = options.canny_low;
  t.high = options.canny_high;
  if (options.auto_thresholds) {
    // L2 magnitude of two independent components: its noise scale is the per-axis sigma.
    const double gradient_sigma = t.noise_sigma * gradientNoiseGain(options.blur_sigma_px);
    t.high = std::max(options.min_canny_high, options.noise_factor * gradient_sigma);
    if (options.texture_factor > 0.0) {
      t.gradient_quantile = gradientQuantile(bgx, bgy, options.texture_quantile);
      t.high = std::max(t.high, options.texture_factor * t.gradient_quantile);
    }
    t.low = options.low_ratio * t.high;
  }
  return t;
}

}  // namespace mfcalib::calib
