#pragma once
// Depth-discontinuous and intensity (paint) edges of a spinning LiDAR, found along its rings.
//
// One sweep of a 64-ring sensor is sparse across rings (0.17-1 deg apart) and dense along them
// (0.2 deg): a 2D detector on the ring x azimuth image smears across rings whose ground points lie
// metres apart, and raw depth jumps land mostly in trees. So edges are found along each ring, then
// kept only when the neighbouring ring confirms them:
//  - depth edge: a range jump between neighbouring points of a ring, the nearer point kept (the
//    foreground), and the foreground surface continuing smoothly for `continuity_points` more points
//    away from the jump (leaves and branches do not), or, above the sensor, ending again within
//    that many points (a thin post); or, above the sensor, the last return before the sky (a run of
//    columns without returns);
//  - paint edge: an intensity step between neighbouring points of a ring on one smooth surface (no
//    range jump; the points on both sides lie on a line, as a ring does on a plane such as the road),
//    bright side at least `paint_min_ratio` times the dark one;
//  - confirmation: a candidate of the same kind and the same side (foreground side, bright side) on
//    an adjacent ring within `confirm_px` columns; chains of such links shorter than `min_chain`
//    candidates are dropped. The links give the edge's 3D tangent (the matcher's direction test).
// Edge point: the midpoint of the two points across the step (the edge lies between them); for a
// depth edge at the foreground's range, on the ray halfway between the two bearings (the beam
// model then moves it back by the footprint, Sec. III-C).
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

struct RingEdgeOptions {
  bool enabled = true;
  int max_gap_px = 2;  // dropouts
  double jump_min = 0.3;
  double jump_relative = 0.05;
  int continuity_points = 2;
  double smooth_min = 0.05;
  double smooth_relative = 0.02;
  double paint_min_step = 8.0;
  double paint_min_ratio = 1.8;
  int paint_window = 2;
  double line_tolerance = 0.03;
  double line_tolerance_relative = 0.002;
  int confirm_px = 4;
  double link_max_m = 1.5;
  int min_chain = 3;
  /// Poles, posts and signs above the sensor are seen against the sky, where no range jump exists
  /// (road-b: its traffic-light posts and lamp posts had no depth edge at all). Below
  /// sky_min_elevation_deg a run without returns may be a dark or far surface.
  bool sky_edges = true;
  int sky_gap_px = 4;
  double sky_min_elevation_deg = 0.0;
  /// A 0.2 deg column is 7 cm at 20 m, so lamp and traffic-light posts are one or two columns wide
  /// and the continuity test drops them (road-b: 180 more depth edge points with them). Below the
  /// sensor such runs are mostly fence wires and foliage (road-b: 8,015 depth edge points without
  /// the elevation limit instead of 2,355, fewer of them matched).
  bool thin_posts = true;
  double thin_min_elevation_deg = 0.0;
  /// The tops and bottoms of objects run along the rings and fix the vertical translation against
  /// the pitch (cross_ring_edges.hpp). Rings farther apart than cross_max_spacing_deg leave the
  /// edge's elevation too open.
  bool cross_edges = true;
  int cross_min_run = 3;
  double cross_max_spacing_deg = 0.5;
  int cross_stride = 2;
  double cross_surface_m = 0.2;
  double cross_surface_relative = 0.005;
  /// The boundaries that run along the rings (a zebra stripe's ends, stop lines), with the paint
  /// thresholds above (cross_ring_paint.hpp); the boundary's elevation is only known to half the
  /// ring spacing.
  bool cross_paint = true;
  double cross_paint_max_spacing_deg = 0.25;
  void check() const;  ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "on ring grids, find edges along each ring (replaces the 2D detector there)");
    v.option("max_gap_px", max_gap_px, "px", "ring neighbours may be this many empty pixels apart");
    v.option("jump_min", jump_min, "m", "smallest range jump along a ring");
    v.option("jump_relative", jump_relative, "", "the jump threshold grows with range: max(jump_min, this x range)");
    v.option("continuity_points", continuity_points, "points", "foreground points that must continue past a depth edge");
    v.option("smooth_min", smooth_min, "m", "ring neighbours on one surface differ in range by less than max(smooth_min, ...)");
    v.option("smooth_relative", smooth_relative, "", "... smooth_relative x range)");
    v.option("paint_min_step", paint_min_step, "intensity", "smallest intensity step of a paint edge (0-255 units)");
    v.option("paint_min_ratio", paint_min_ratio, "", "smallest ratio of the bright side's intensity to the dark side's");
    v.option("paint_window", paint_window, "points", "points averaged on each side of a paint step");
    v.option("line_tolerance", line_tolerance, "m", "paint points' largest distance from their fitted line, plus ...");
    v.option("line_tolerance_relative", line_tolerance_relative, "", "... this times the range");
    v.option("confirm_px", confirm_px, "px", "columns searched on the adjacent rings for a confirming candidate");
    v.option("link_max_m", link_max_m, "m", "a confirming candidate farther away (3D) is another edge");
    v.option("min_chain", min_chain, "rings", "candidates linked across rings that make an edge");
    v.option("sky_edges", sky_edges, "", "a ring's last return before sky_gap_px empty columns, above sky_min_elevation_deg, is an edge");
    v.option("sky_gap_px", sky_gap_px, "px", "columns without a return beyond a sky edge");
    v.option("sky_min_elevation_deg", sky_min_elevation_deg, "deg", "sky edges only above this elevation (LiDAR frame)");
    v.option("thin_posts", thin_posts, "", "depth edges of foregrounds narrower than continuity_points + 1 columns, above thin_min_elevation_deg");
    v.option("thin_min_elevation_deg", thin_min_elevation_deg, "deg", "thin-post edges only above this elevation");
    v.option("cross_edges", cross_edges, "", "depth edges across rings: the tops and bottoms of objects");
    v.option("cross_min_run", cross_min_run, "points", "ring neighbours in a straight, smooth foreground run");
    v.option("cross_max_spacing_deg", cross_max_spacing_deg, "deg", "largest elevation spacing of the two rings of an edge across rings");
    v.option("cross_stride", cross_stride, "columns", "one edge point every this many columns of a run");
    v.option("cross_surface_m", cross_surface_m, "m",
             "the other ring's return within this (+ relative x range) of the foreground's surface continues it: no edge");
    v.option("cross_surface_relative", cross_surface_relative, "", "the relative part of cross_surface_m");
    v.option("cross_paint", cross_paint, "", "paint edges across rings (stripe ends, stop lines)");
    v.option("cross_paint_max_spacing_deg", cross_paint_max_spacing_deg, "deg", "largest elevation spacing of a ring pair for paint edges across rings");
  }
};

struct RingEdgeStats {
  std::size_t depth_candidates = 0, paint_candidates = 0;  ///< before confirmation
  /// Depth candidates whose ring neighbour past the foreground returned nothing (a dropout: the
  /// background's return lies two or more columns on), before confirmation
  std::size_t depth_dropout_candidates = 0;
  std::size_t depth_points = 0, paint_points = 0;  ///< both include the edges across rings
};

/// Edges of a ring-grid image (img.grid == kRing). Depth edges first, then paint edges, each in
/// row-major order. `depth`/`paint` switch the kinds.
std::vector<LidarEdgePoint> extractRingEdges(const SphericalImage& img, const RingEdgeOptions& options,
                                             bool depth, bool paint, RingEdgeStats* stats);

}  // namespace mfcalib::calib
