#pragma once
// A picture of a simulated cloud seen from above (LiDAR frame: x forward = up in the picture,
// y left = left), so a person can see the scene's layout and where the beam inflated edges:
// true-surface points grey by height, inflation points red, bleeding points yellow, erosion blue.
#include <cstdint>
#include <vector>

#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::sim {

struct TopViewOptions {
  int size_px = 800;           ///< square picture, pixels
  double extent_m = 0.0;       ///< half-width of the area shown, metres; 0 = fit the cloud (98th percentile)
  std::size_t max_points = 2000000;  ///< evenly subsampled beyond this (labelled artefacts are always drawn)
  void check() const;
};

/// Throws mfcalib::Error for an empty cloud or bad options.
Image8 renderTopView(const PointCloud& cloud, const TopViewOptions& options = {});
/// The same picture from the points and their labels (empty: none), as a streamed capture keeps
/// them (lidar_sink.hpp) instead of a whole cloud.
Image8 renderTopView(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint8_t>& labels,
                     const TopViewOptions& options = {});

}  // namespace mfcalib::sim
