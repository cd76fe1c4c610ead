#pragma once
// Private: depth edges across the rings of a spinning LiDAR (ring_edges.hpp finds those along them).
//
// A range jump along a ring finds an object's sides: poles, posts, the vertical outlines of cars and
// signs. Its top and bottom (a car's roof, a traffic light's box, a sign board, a lamp arm, a fence's
// top rail, a roof line against the sky) run along the rings, and show as a jump from one ring to the
// next at the same bearing. Those are the edges that tell the camera's height from its pitch: a
// vertical edge does not move when the pose moves up or down, and without horizontal edges at
// several depths one sweep of road-b left the vertical translation free over 30 cm (docs/real-data.md).
//
// A cross-ring edge at column c between ring r (the foreground, range R) and the adjacent ring r2
// (above or below):
//  - every return of r2 within one column of c lies farther than R + max(jump_min, jump_relative R),
//    or r2 has no return there, r2 is above r and the point lies above sky_min_elevation_deg (sky);
//  - r2's return is not where the foreground surface would continue: the ground's rings lie metres
//    apart in range, so the line through the foreground points of r and of the ring on the other
//    side, extended to r2's bearing, must fall short of r2's range by the jump (a thin object, whose
//    other side is farther too, passes);
//  - the candidates form a run of at least cross_min_run ring neighbours on one smooth, straight
//    foreground (foliage is neither), and the two rings lie at most cross_max_spacing_deg apart (the
//    edge is only known to lie between them).
// Edge point: on the foreground's bearing, at the elevation halfway between the two rings, at the
// foreground's range (as along the rings, the beam model then moves it back, Sec. III-C). One point
// every cross_stride columns of a run: the run's points share one quantisation error (where between
// the rings the edge lies), so more of them would only weigh that one error more.
#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/ring_edges.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

/// Per row of a ring-grid image: the mean elevation of its returns (rad), NaN for an empty row.
std::vector<double> ringRowElevations(const SphericalImage& img);

/// A ring-grid image seen by column c and row (ring) r, for the edges across rings (depth here,
/// paint in cross_ring_paint.hpp); the thresholds of RingEdgeOptions as functions of the range.
struct RingGrid {
  const SphericalImage& img;
  const RingEdgeOptions& o;
  float iscale;  ///< the image's intensities times this are 0-255

  bool filled(int c, int r) const {
    return r >= 0 && r < img.height && c >= 0 && c < img.width && img.filled(img.pixel(c, r));
  }
  Eigen::Vector3d P(int c, int r) const { return img.fg_centroid[img.pixel(c, r)].cast<double>(); }
  double R(int c, int r) const { return img.min_range[img.pixel(c, r)]; }
  double I(int c, int r) const { return img.intensity[img.pixel(c, r)] * iscale; }
  double jump(double range) const { return std::max(o.jump_min, o.jump_relative * range); }
  double smooth(double range) const { return std::max(o.smooth_min, o.smooth_relative * range); }
  double surface(double range) const { return o.cross_surface_m + o.cross_surface_relative * range; }
  /// The return of row r nearest to column c (c itself first), -1 when none within a column.
  int nearest(int c, int r) const {
    for (int dc : {0, -1, 1})
      if (filled(c + dc, r)) return c + dc;
    return -1;
  }
};

/// Distance of b from the surface through c and a (m), in the vertical plane of the bearing
/// (horizontal distance, height): 0 when b continues the surface the rings of c and a lie on.
double offRingSurface(const Eigen::Vector3d& a, const Eigen::Vector3d& c, const Eigen::Vector3d& b);

/// Depth edges across rings of a ring-grid image (options in RingEdgeOptions, cross_*), with the
/// rows' elevations of ringRowElevations.
std::vector<LidarEdgePoint> extractCrossRingEdges(const RingGrid& grid, const std::vector<double>& elevation);

}  // namespace mfcalib::calib
