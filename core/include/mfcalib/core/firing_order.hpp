#pragma once
// The rings of a spinning LiDAR's sweep from the order of its points, for files that store no ring
// field but keep the firing order laser by laser (KITTI's velodyne .bin): each laser's points
// sweep the azimuth once, in one direction, and the next laser starts where the sweep wraps past
// the scan's seam. Elevation alone cannot tell an HDL-64's lasers apart at short range (its two
// blocks sit centimetres apart vertically, so their cones cross), the order can.
//
// The seam is one azimuth shared by every laser (the scan is cut there); a laser whose first
// returns are missing (sky, a dropout) must not move it, so it is chosen where the points near it
// fit their lasers' elevations best, not at the first point.
#include <cstdint>
#include <string>
#include <vector>

#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib {

struct FiringOrderOptions {
  /// Of the steps between consecutive points, at least this fraction must turn the same way
  /// (a sweep laser by laser turns forward at every step; a cloud stored firing by firing, or
  /// sorted otherwise, turns both ways).
  double min_forward_fraction = 0.98;
  /// A backward step up to this is jitter (a laser's offset from the rotation axis moves its
  /// points' azimuth with range); a larger one is a forward gap of more than half a turn.
  double max_jitter_deg = 2.0;
  int min_rings = 8, max_rings = 256;
  /// Each ring must hold at least this fraction of the mean ring's points.
  double min_ring_fraction = 0.1;
  /// Far points (beyond far_range_m) of one laser lie within this of their ring's median
  /// elevation; at least min_consistent_fraction of them must.
  double far_range_m = 10.0;
  double elevation_tolerance_deg = 0.25;
  double min_consistent_fraction = 0.8;
  void check() const;  ///< throws mfcalib::Error
};

struct FiringOrderRings {
  bool ok = false;
  std::string problem;              ///< why the order is not a firing order (when !ok)
  std::vector<std::uint16_t> ring;  ///< per point, 0 = the first laser in the file (when ok)
  int rings = 0;
  double seam_azimuth_deg = 0.0;    ///< where each laser's sweep starts, atan2(y, x) in degrees
  double turns = 0.0;               ///< azimuth swept from the first point to the last, in turns
  bool counter_clockwise = true;    ///< the sweep's direction seen from above (+z)
  double consistent_fraction = 0.0; ///< of the far points, within elevation_tolerance_deg of their ring
};

/// Rings from the order of `cloud`'s points (see above). Never throws for the data: a cloud whose
/// order does not look like a firing order laser by laser comes back with ok = false and the
/// problem in words.
FiringOrderRings ringsFromFiringOrder(const PointCloud& cloud, const FiringOrderOptions& options = {});

}  // namespace mfcalib
