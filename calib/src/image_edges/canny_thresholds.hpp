#pragma once
// Private: the Canny thresholds of the image edges (image_edges.hpp), fixed or following the image's
// own noise (Immerkaer's estimate, propagated through the blur and the Sobel kernel) and, for
// textured photographs, a quantile of its gradient magnitude.
#include <opencv2/core.hpp>

#include "mfcalib/calib/image_edges/image_edges.hpp"

namespace mfcalib::calib {

struct CannyThresholds {
  double noise_sigma = 0.0;        ///< grey-level noise (1-sigma, 8-bit units)
  double gradient_quantile = 0.0;  ///< auto with texture_factor > 0: the texture_quantile of the gradient magnitude
  double low = 0.0, high = 0.0;    ///< Canny's hysteresis thresholds
};

/// `src`: the grey image; `bgx`, `bgy`: the gradient of the blurred grey image, as Canny sees it.
CannyThresholds cannyThresholds(const cv::Mat& src, const cv::Mat& bgx, const cv::Mat& bgy, const ImageEdgeOptions& options);

}  // namespace mfcalib::calib
