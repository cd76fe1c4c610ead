#pragma once
// Private: paint edges across the rings of a spinning LiDAR (ring_edges.hpp finds those along them).
//
// Along a ring, an intensity step finds the paint boundaries the ring crosses: the sides of lane
// lines and zebra stripes, which run away from the sensor. The boundaries that run across the road
// (a stripe's near and far ends, stop lines, the ends of lane dashes) run along the rings, and show
// as a step from one ring to the next at one bearing. They are horizontal in the image and, like the
// depth edges across rings (cross_ring_edges.hpp), fix the camera's height against its pitch.
//
// A cross-ring paint edge between ring r and the ring below it, r2, at column c:
//  - both returns lie on one surface: r2's return continues the surface through r and the ring
//    above r, and r's continues the one through r2 and the ring below r2 (offRingSurface, within
//    cross_surface_m + cross_surface_relative * range), where those rings have a return;
//  - the intensity step between the two rings (each averaged over paint_window - 1 columns either
//    side, on the surface) is at least paint_min_step and paint_min_ratio, after the pair's median
//    step over all its columns is taken off: each laser of a spinning LiDAR has its own intensity
//    response, and two rings may differ everywhere by more than the paint thresholds;
//  - the step is the largest of its sign at that column among this pair and the pairs above and
//    below (a beam footprint half on the paint gives one mixed ring and two weaker steps);
//  - such columns form a straight, smooth run of at least cross_min_run along ring r;
//  - the two rings lie at most cross_paint_max_spacing_deg apart: the boundary is only known to lie
//    between them, and at 0.17 deg (a 64-ring sensor's dense band) that is within +-3 px of a
//    2000 px camera; at the 1 deg of its outer rings it would be +-18 px, no use at a 4 px match.
// Edge point: halfway between the two returns (on the surface), one every cross_stride columns of a
// run (they share one quantisation error), tangent along the run, normal across the surface toward
// the sensor.
#include <vector>

#include "mfcalib/calib/lidar_edges/cross_ring_edges.hpp"
#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/ring_edges.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

/// Paint (intensity) edges across rings of a ring-grid image (options in RingEdgeOptions:
/// cross_paint*, the paint thresholds, cross_min_run, cross_stride, cross_surface_*), with the
/// rows' elevations of ringRowElevations.
std::vector<LidarEdgePoint> extractCrossRingPaint(const RingGrid& grid, const std::vector<double>& elevation);

}  // namespace mfcalib::calib
