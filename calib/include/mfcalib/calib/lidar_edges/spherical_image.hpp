#pragma once
// The LiDAR's own image of the scene (MFCalib Sec. III-C): every point goes to the pixel of its
// bearing in the LiDAR frame. Two grids:
//  - spherical: (azimuth, elevation) at a fixed angular step, for non-repetitive scanners (Livox);
//  - ring: (ring, azimuth), the natural grid of a spinning LiDAR, rows sorted by the rings' mean
//    elevation (top row = highest ring), whatever the sensor's ring numbering.
// Each pixel keeps its points (indices, grouped by pixel), their mean intensity, the minimum and
// median range, and the centroid of its FOREGROUND points (range within a tolerance of the
// minimum): at a depth jump a pixel may hold both surfaces, and the edge belongs to the nearer one.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::calib {

enum class ImageGrid : int { kAuto = 0, kSpherical = 1, kRing = 2 };
std::string imageGridName(ImageGrid g);  ///< "auto", "spherical", "ring"

inline constexpr ChoiceNames<3> kImageGridNames{"auto", "spherical", "ring"};

struct SphericalImageOptions {
  ImageGrid grid = ImageGrid::kAuto;
  double resolution_deg = 0.1;
  double ring_azimuth_resolution_deg = 0.2;  // VLP-16 / Pandar at 10 Hz
  std::string ring_field = "ring";
  bool estimate_rings = true;
  int max_pixels = 40'000'000;  // memory
  void check() const;           ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.choice("grid", grid, kImageGridNames, "the LiDAR image's grid: auto is the ring grid when the cloud has a ring field");
    v.option("resolution_deg", resolution_deg, "deg", "spherical grid: pixel size in azimuth and elevation");
    v.option("ring_azimuth_resolution_deg", ring_azimuth_resolution_deg, "deg", "ring grid: pixel width in azimuth");
    v.option("ring_field", ring_field, "", "name of the cloud's ring (laser index) field");
    v.option("estimate_rings", estimate_rings, "", "without a ring field, estimate the rings of a spinning LiDAR from elevation bands");
    v.option("max_pixels", max_pixels, "pixels", "refuse a LiDAR image larger than this (memory)");
  }
};

struct SphericalImage {
  ImageGrid grid = ImageGrid::kSpherical;  ///< the grid actually used (never kAuto)
  int width = 0, height = 0;
  // Spherical grid: column = floor((az - az0) / res_az), row = floor((el_top - el) / res_el).
  // Ring grid: column from azimuth as above, row = ring_row[ring].
  double az0 = 0.0, el_top = 0.0, res_az = 0.0, res_el = 0.0;  ///< radians
  std::vector<int> ring_row;               ///< ring value -> row (-1: unused value)
  bool rings_estimated = false;            ///< ring grid from elevation bands (no ring field)

  std::vector<std::uint32_t> offsets;      ///< width*height + 1; pixel p owns indices[offsets[p]..offsets[p+1])
  // Per slot (the points grouped by pixel). The points and intensities are read from the cloud
  // through `indices` rather than copied: a copy would be 16 bytes of fresh memory per point.
  std::vector<std::uint32_t> indices;      ///< cloud point index, ascending within a pixel
  std::vector<float> slot_range;           ///< |point| (m)
  const PointCloud* cloud = nullptr;       ///< the cloud the image was built from: must outlive slotPoint/slotIntensity
  std::vector<float> intensity;            ///< per pixel: mean intensity (0 if empty)
  std::vector<float> min_range;            ///< per pixel (m), 0 if empty
  std::vector<float> median_range;         ///< per pixel (m), 0 if empty
  std::vector<Eigen::Vector3f> fg_centroid;  ///< per pixel: mean of the foreground points
  std::vector<std::uint32_t> fg_count;     ///< per pixel: number of foreground points
  std::size_t points_mapped = 0, filled_pixels = 0;

  const Eigen::Vector3f& slotPoint(std::uint32_t k) const { return cloud->points[indices[k]]; }  ///< m
  float slotIntensity(std::uint32_t k) const { return cloud->hasIntensity() ? cloud->intensity[indices[k]] : 0.f; }  ///< 0 without intensity
  int pixel(int col, int row) const { return row * width + col; }
  std::uint32_t count(int p) const { return offsets[p + 1] - offsets[p]; }
  bool filled(int p) const { return offsets[p + 1] > offsets[p]; }
};

/// Foreground points of a pixel: range <= min_range + max(fg_abs, fg_rel * min_range).
/// Points outside [min_range, max_range] (max_range <= 0: none) or not finite are not mapped.
/// Throws mfcalib::Error for kRing without the ring field, or an image beyond max_pixels.
SphericalImage buildSphericalImage(const PointCloud& cloud, const SphericalImageOptions& options,
                                   double min_range, double max_range, double fg_abs,
                                   double fg_rel);

/// True when `cloud` has a field named `name` (no dependency on PointCloud::field's definition).
bool hasField(const PointCloud& cloud, const std::string& name);

}  // namespace mfcalib::calib
