#pragma once
// Private: the edge candidates of one ring of a ring-grid image (ring_edges.hpp): range jumps,
// the last returns before the sky, and paint steps, found along the ring before the adjacent rings
// confirm them (ring_edges.cpp).
#include <Eigen/Core>
#include <vector>

#include "mfcalib/calib/lidar_edges/ring_edges.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

enum class RingEdgeKind : int { kDepth = 0, kPaint = 1 };

struct RingCandidate {
  int col = 0;
  RingEdgeKind kind = RingEdgeKind::kDepth;
  int side = 0;             ///< depth: +1 background at higher columns; paint: +1 brighter at higher columns
  Eigen::Vector3d point;    ///< the edge point
  Eigen::Vector3d across;   ///< unit, along the ring toward the background / the bright side
  double strength = 0.0;    ///< paint: the step (non-maximum suppression)
  double fg_intensity = 0.0, bg_range = 0.0, bg_intensity = 0.0, intensity = 0.0;
  bool sky = false;         ///< depth: no return beyond (bg_range 0)
  bool dropout = false;     ///< depth: the firing next to the foreground returned nothing
  int up = -1, down = -1;   ///< linked candidate index on the row above / below
};

/// The candidates of image row `row`: depth edges (with `depth`), edges against the sky (with
/// `depth` and o.sky_edges), paint edges (with `paint`), in that order, each in column order.
/// `iscale` maps the image's intensities to 0-255.
std::vector<RingCandidate> ringCandidates(const SphericalImage& img, const RingEdgeOptions& o, float iscale, int row,
                                          bool depth, bool paint);

}  // namespace mfcalib::calib
