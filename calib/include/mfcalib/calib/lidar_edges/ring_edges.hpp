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
  bool enabled = true;            ///< on ring grids this detector replaces the 2D one
  int max_gap_px = 2;             ///< ring neighbours may be this many empty pixels apart (dropouts)
  double jump_min = 0.3;          ///< m: smallest range jump along a ring ...
  double jump_relative = 0.05;    ///< ... growing with range: max(jump_min, this * range)
  int continuity_points = 2;      ///< foreground points continuing past a depth edge
  double smooth_min = 0.05;       ///< m: neighbours on one surface differ in range by less than ...
  double smooth_relative = 0.02;  ///< ... max(smooth_min, this * range)
  double paint_min_step = 8.0;    ///< intensity units (0-255): smallest paint step
  double paint_min_ratio = 1.8;   ///< bright side / dark side
  int paint_window = 2;           ///< points averaged on each side of a paint step
  double line_tolerance = 0.03;   ///< m: paint points' distance from their line, plus ...
  double line_tolerance_relative = 0.002;  ///< ... this times the range
  int confirm_px = 4;             ///< columns searched on the adjacent rings
  double link_max_m = 1.5;        ///< a confirming candidate farther away (3D) is another edge
  int min_chain = 3;              ///< candidates linked across rings
  /// Depth edges against the sky: a ring's last return before a run of at least sky_gap_px empty
  /// columns, above sky_min_elevation_deg (LiDAR frame), is a foreground edge with nothing behind
  /// it. Poles, posts and signs above the sensor are seen against the sky, where no range jump
  /// exists (road-b: its traffic-light posts and lamp posts had no depth edge at all).
  bool sky_edges = true;
  int sky_gap_px = 4;             ///< columns without a return beyond the edge
  double sky_min_elevation_deg = 0.0;  ///< below this, a run without returns may be a dark or far surface
  /// Depth edges of thin posts: a foreground narrower than continuity_points + 1 columns, with a
  /// jump back to a farther surface on both sides, above thin_min_elevation_deg. A 0.2 deg column
  /// is 7 cm at 20 m, so lamp and traffic-light posts are one or two columns wide and the
  /// continuity test dropped them (road-b: 180 more depth edge points, and from the reference
  /// 0.30 deg / 7.8 cm instead of 0.33 deg / 11.1 cm). Below the sensor such runs are mostly
  /// fence wires and foliage (without the elevation limit road-b had 8,015 depth edge points, not
  /// 2,355, and matched fewer of them).
  bool thin_posts = true;
  double thin_min_elevation_deg = 0.0;
  /// Depth edges across rings (cross_ring_edges.hpp): the tops and bottoms of objects, which run
  /// along the rings and fix the vertical translation against the pitch.
  bool cross_edges = true;
  int cross_min_run = 3;               ///< ring neighbours in a run (a straight, smooth foreground)
  double cross_max_spacing_deg = 0.5;  ///< rings farther apart leave the edge's elevation too open
  int cross_stride = 2;                ///< one edge point every this many columns of a run
  /// m: the other ring's return within this of the foreground's surface (this + relative *
  /// range), across the surface) continues it (the ground's next ring) and is no edge
  double cross_surface_m = 0.2;
  double cross_surface_relative = 0.005;
  /// Paint edges across rings (cross_ring_paint.hpp): the boundaries that run along the rings (a
  /// zebra stripe's ends, stop lines), with the paint thresholds above, on ring pairs at most
  /// cross_paint_max_spacing_deg apart (the boundary's elevation is only known to half of that).
  bool cross_paint = true;
  double cross_paint_max_spacing_deg = 0.25;
  void check() const;             ///< throws mfcalib::Error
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
