#pragma once
// Private: the first steps of buildSphericalImage (spherical_image.hpp): the bearing of every
// point, its ring (the ring field, or estimated from elevation bands), the grid those span,
// and the pixel of every point.
#include <cstdint>
#include <vector>

#include "mfcalib/calib/lidar_edges/spherical_image.hpp"
#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/core/uninit_vector.hpp"

namespace mfcalib::calib {

struct PointPixels {
  /// The image without its pixels' contents: grid, width, height, angles, ring rows,
  /// rings_estimated and points_mapped set.
  SphericalImage grid;
  UninitVector<std::int32_t> pixel;  ///< per cloud point, -1: not mapped
};

/// Throws mfcalib::Error as buildSphericalImage documents (ring grid without rings, no point in
/// range, too many pixels).
PointPixels mapPointsToGrid(const PointCloud& cloud, const SphericalImageOptions& options, double min_range,
                            double max_range);

}  // namespace mfcalib::calib
