#pragma once
// The ground plane of a LiDAR scan, found by RANSAC on the spherical image's foreground centroids,
// so that intensity edges on it can be judged by reflectivity rather than by echo strength
// (divideByGroundIncidence, used by the spherical edges when incidence_compensation is on).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

struct GroundPlaneOptions {
  double max_tilt_deg = 30.0;
  double min_depth_m = 0.3;
  double tolerance_m = 0.05;  // grows with range (range noise)
  int iterations = 300;       // deterministic: drawn from `seed`
  std::size_t sample_pixels = 20000;
  double min_inlier_fraction = 0.05;
  double neighbour_deg = 1.0;
  std::uint64_t seed = 1;
  void check() const;  ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.option("max_tilt_deg", max_tilt_deg, "deg", "the ground's normal lies within this of the LiDAR's +z axis");
    v.option("min_depth_m", min_depth_m, "m", "the ground lies at least this far below the LiDAR");
    v.option("tolerance_m", tolerance_m, "m", "inlier distance at 10 m range, growing with range");
    v.option("iterations", iterations, "hypotheses", "RANSAC hypotheses");
    v.option("sample_pixels", sample_pixels, "pixels", "pixels scored per hypothesis (a fixed stride over the image)");
    v.option("min_inlier_fraction", min_inlier_fraction, "", "fewer inliers among the scored pixels: no ground");
    v.option("neighbour_deg", neighbour_deg, "deg", "a pixel counts only when the pixel this far above or below it is on the plane too");
    v.option("seed", seed, "", "seed of the RANSAC hypotheses");
  }
};

struct GroundPlane {
  bool found = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, pointing up (toward the LiDAR)
  double offset = 0.0;                                ///< normal . x = offset on the plane (m, < 0)
  double inlier_fraction = 0.0;
  /// Is the point on the plane, within the tolerance at its range?
  bool contains(const Eigen::Vector3d& x, const GroundPlaneOptions& o) const;
};

GroundPlane findGroundPlane(const SphericalImage& img, const GroundPlaneOptions& options);

/// Per pixel of the image: 0 unfilled, 1 filled off the ground, 2 on it (GroundPlane::contains of
/// its foreground centroid); all 0 or 1 when no ground was found. Computed once for the division
/// and the border below, which both need it.
std::vector<std::uint8_t> groundPixels(const SphericalImage& img, const GroundPlane& ground, const GroundPlaneOptions& options);

/// For every pixel on the ground (`on_ground` from groundPixels), intensity[p] /= max(cos(incidence),
/// min_cos). `intensity` holds width * height values (the spherical image's layout).
void divideByGroundIncidence(const SphericalImage& img, const GroundPlane& ground, const std::vector<std::uint8_t>& on_ground,
                             double min_cos, float* intensity);

/// 1 for every filled pixel on the ground with a filled 4-neighbour off it, and for that neighbour:
/// where the division switches on or off. The division makes an intensity step there that is no
/// reflectivity edge: the foot of a wall or a cabinet lies within the inlier tolerance of the floor
/// (5 cm), is divided by the floor's grazing cosine, and outlines a bright band 5 cm high (office:
/// intensity edges 12 px above the cabinets' bottoms at the true pose). Unfilled pixels count as
/// neither, so holes in the scan make no border. Same layout as the image.
std::vector<std::uint8_t> groundBorder(const SphericalImage& img, const std::vector<std::uint8_t>& on_ground);

}  // namespace mfcalib::calib
