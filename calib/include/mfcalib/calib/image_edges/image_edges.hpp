#pragma once
// Image edges (Sec. III-A / III-D-1 of the paper): Canny on the camera image, small components dropped,
// every surviving edge pixel moved to the sub-pixel maximum of the gradient across the edge, put in a
// 2D nearest-neighbour index (for the kappa-NN line fit of the matcher) and a distance transform (for
// the coarse stage's alignment score).
//
// Thresholds: by default they follow the image's own noise (Immerkaer's estimate of the grey-level
// sigma, propagated through the blur and the Sobel kernel), so that a dim, low-contrast image keeps
// its weak silhouettes and a noisy one does not fill with speckle; fixed thresholds remain an option.
// Why sub-pixel: Canny's pixel grid puts each edge up to 0.5 px off, and at depth jumps the side it
// picks is the same along a whole edge, a bias the registration turns into a pose error.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/image_io.hpp"

namespace mfcalib::calib {

struct ImageEdgeOptions {
  bool auto_thresholds = true;
  double noise_factor = 8.0;
  double low_ratio = 0.4;
  double min_canny_high = 12.0;  // a noise-free image still has quantisation
  /// For real photographs, whose texture (asphalt, foliage) lies far above their sensor noise. Off
  /// (0) by default: on the simulated facade it removes brick edges the pose needs (measured:
  /// translation 1-sigma 1.1x the bound at 1.5); scenes/real/config.yaml sets 1.5.
  double texture_quantile = 0.85;
  double texture_factor = 0.0;
  double canny_low = 40.0;
  double canny_high = 100.0;
  bool subpixel = true;
  bool srgb_input = true;
  double blur_sigma_px = 1.0;
  /// Less than the detection's blur: a shading ramp inside a limb drags a wider blur's peak outward
  /// (0.65 against 0.38 px, test_image_edges).
  double subpixel_blur_sigma_px = 0.5;
  bool l2_gradient = true;
  int min_component_px = 30;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("auto_thresholds", auto_thresholds, "",
             "Canny thresholds from the image's noise: high = max(min_canny_high, noise_factor x gradient noise), low = low_ratio x high");
    v.option("noise_factor", noise_factor, "sigma", "automatic high threshold, in gradient-noise sigmas");
    v.option("low_ratio", low_ratio, "", "automatic low threshold as a fraction of the high one");
    v.option("min_canny_high", min_canny_high, "grey levels", "the automatic high threshold is never below this");
    v.option("texture_quantile", texture_quantile, "", "quantile of the gradient magnitude that measures the image's texture");
    v.option("texture_factor", texture_factor, "",
             "the automatic high threshold is never below this times the texture quantile (0: off)");
    v.option("canny_low", canny_low, "grey levels", "fixed thresholds: hysteresis low threshold (Sobel 3x3 gradient of an 8-bit image)");
    v.option("canny_high", canny_high, "grey levels", "fixed thresholds: hysteresis high threshold");
    v.option("subpixel", subpixel, "", "move edge pixels to the gradient maximum across the edge (parabola fit)");
    v.option("srgb_input", srgb_input, "", "the image is sRGB-encoded: sub-pixel positions are found in linear light");
    v.option("blur_sigma_px", blur_sigma_px, "px", "Gaussian blur before Canny (0: none)");
    v.option("subpixel_blur_sigma_px", subpixel_blur_sigma_px, "px", "blur for the sub-pixel gradient peak (< 0: blur_sigma_px)");
    v.option("l2_gradient", l2_gradient, "", "exact gradient magnitude instead of |gx| + |gy|");
    v.option("min_component_px", min_component_px, "pixels", "drop 8-connected edge components with fewer pixels");
  }
};

/// A fixed-grid nearest-neighbour index over 2D points: exact k-NN, O(k) cells per query for
/// edge-pixel densities. Chosen over a KD-tree because the points are integer pixels in a bounded image.
class PixelIndex {
 public:
  void build(const std::vector<Eigen::Vector2d>& points, int width, int height, int cell_px = 8);
  /// The up-to-k nearest points within max_radius (pixels) of q, nearest first; returns how many.
  int knn(const Eigen::Vector2d& q, int k, double max_radius, int* indices, double* sq_dists) const;
  std::size_t size() const { return points_.size(); }
  const Eigen::Vector2d& point(int i) const { return points_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<Eigen::Vector2d> points_;  ///< own copy, so the index stays valid when its owner moves
  int cell_ = 8, cols_ = 0, rows_ = 0;
  std::vector<int> cell_start_;  ///< CSR: points of cell c are order_[cell_start_[c] .. cell_start_[c+1])
  std::vector<int> order_;
};

struct ImageEdges {
  int width = 0, height = 0;
  std::vector<Eigen::Vector2d> pixels;  ///< edge positions (u, v), pixels: sub-pixel, or the pixel centres
  std::vector<std::uint8_t> mask;       ///< width*height, 255 on edge pixels
  std::vector<float> distance;          ///< width*height, Euclidean distance to the nearest edge pixel, pixels
  PixelIndex index;                     ///< over `pixels`
  /// Per edge pixel (aligned with `pixels`): the unit image gradient, normal to the edge. Empty when
  /// unknown (edges built from a mask).
  std::vector<Eigen::Vector2f> normals;
  /// width*height: index into `pixels` of the (approximately, 5x5 chamfer) nearest edge pixel; empty
  /// with `normals`. Lets the coarse stage test directions at the cost of a table lookup.
  std::vector<std::int32_t> nearest;

  /// Distance transform at a (rounded) pixel; `outside` for points off the image.
  float distanceAt(double u, double v, float outside) const;
  /// Unit normal of the nearest edge pixel at a (rounded) pixel, or nullptr (off the image, unknown).
  const Eigen::Vector2f* nearestNormalAt(double u, double v) const;
};

struct ImageEdgeResult {
  ImageEdges edges;
  std::size_t canny_pixels = 0;        ///< edge pixels Canny found
  std::size_t components = 0;          ///< 8-connected components before filtering
  std::size_t dropped_components = 0;  ///< components smaller than min_component_px
  double noise_sigma = 0.0;            ///< estimated grey-level noise (1-sigma, 8-bit units)
  double gradient_quantile = 0.0;      ///< auto: the texture_quantile of the gradient magnitude (0: floor off)
  double canny_low = 0.0, canny_high = 0.0;  ///< the thresholds used
  double time_ms = 0.0;
};

/// Canny + component filter + index + distance transform. Accepts grey or colour 8-bit images.
/// Throws mfcalib::Error for an empty image or invalid options.
ImageEdgeResult extractImageEdges(const Image8& image, const ImageEdgeOptions& options);

/// Builds ImageEdges from a binary mask (non-zero = edge), as tests and synthetic scenes need.
ImageEdges imageEdgesFromMask(int width, int height, const std::vector<std::uint8_t>& mask);

}  // namespace mfcalib::calib
