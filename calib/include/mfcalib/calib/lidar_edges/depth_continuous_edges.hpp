#pragma once
// Depth-continuous edges: where two planes meet (after Yuan et al. 2021, the paper's ref.
// [pixel-level], used by MFCalib Sec. III-C). The cloud is cut into voxels, planes are fitted in
// each voxel (voxel_planes.hpp), and every pair of planes whose normals differ by an angle in
// [min_angle_deg, max_angle_deg] gives an intersection line. The part of the line inside the voxel
// is sampled every `sample_step`, and a sample is kept only where points of BOTH planes lie near
// it, so that a line where two planes would meet but do not (a gap, an occlusion) gives nothing.
//
// Voxel boundaries: planes are fitted to the points of the voxel grown by `voxel_margin` on each
// side, and the line is sampled inside the voxel grown by half that margin. So an edge lying on a
// voxel face (a wall at x = 6 with a 1 m grid) is still seen whole by the voxels around it, each
// fitting it slightly differently; where they overlap, the first voxel's samples (in voxel key
// order) are kept and later samples within max(0.6 sample_step, thickness / 2) of a kept one are
// dropped, so no edge is reported twice. (This replaces Yuan's merging of planes across voxels,
// with the same purpose.)
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/voxel_planes.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::calib {

struct DepthContinuousOptions {
  bool enabled = true;
  double voxel_size = 1.0;  // about 0.5 indoors, 1.0 outdoors (Yuan's values)
  double voxel_margin = 0.1;
  PlaneFitOptions plane;
  double min_angle_deg = 30.0;
  double max_angle_deg = 150.0;
  double sample_step = 0.005;
  /// Beyond the band near the line where the two planes' points cannot be told apart.
  double support_radius = 0.05;
  int min_support_points = 3;
  double min_segment_length = 0.1;
  /// Near their intersection the beam mixes both planes; the relative margin is about the Avia's
  /// wide footprint radius.
  double refit_margin = 0.03;
  double refit_margin_relative = 0.005;
  /// A plane with too few points beyond that band (a floor strip between a nearer board and a wall,
  /// seen at grazing incidence, where the footprint's mixing band is longer than the strip) may be
  /// all mixed points, tilted toward the brighter plane: on a simulated beam scene its line sat 3 cm
  /// below the junction (1.8 px). On, such a pair's line is dropped instead of kept unrefitted. Off
  /// by default: it pays on the tuning populations but not on two fresh ones, and it costs the bundled
  /// open scene's Table 1 cell 0.028 -> 0.040 deg (docs/validation.md, "Plane pairs too narrow to refit").
  bool drop_unrefitted = false;
  /// A pole's or a bollard's curved side fits as a fan of narrow or bent planes whose
  /// intersections lie inside it, where the image has no edge (on the street scene they pulled the
  /// pose 0.4 deg / 6 cm off the truth); voxel_planes.hpp, flatAcrossLine.
  bool flat_test = true;
  FlatnessOptions flatness;
  /// A face seen edge-on (a column's side) puts its crease within a few pixels of its silhouette,
  /// and matching confuses the two.
  double min_apparent_width_deg = 0.3;
  /// 2 M is ample: it still leaves > 2,000 points per m^2 at 30 m for a 30 s Avia cloud.
  std::size_t max_points = 2'000'000;
  std::uint64_t seed = 1;
  void check() const;  ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "extract depth-continuous edges (plane-plane intersections)");
    v.option("voxel_size", voxel_size, "m", "edge length of the voxels planes are fitted in");
    v.option("voxel_margin", voxel_margin, "m", "planes also see the points this far outside their voxel");
    v.group("plane", plane, "plane fitting in each voxel (greedy RANSAC, PCA refit)");
    v.option("min_angle_deg", min_angle_deg, "deg", "smallest angle between the two sensor-facing plane normals of a pair");
    v.option("max_angle_deg", max_angle_deg, "deg", "largest angle between the two plane normals of a pair");
    v.option("sample_step", sample_step, "m", "distance between edge samples along an intersection line");
    v.option("support_radius", support_radius, "m", "a sample needs points of each plane within this distance");
    v.option("min_support_points", min_support_points, "points", "points of each plane needed near a sample");
    v.option("min_segment_length", min_segment_length, "m", "shorter runs of kept samples are dropped as specks");
    v.option("refit_margin", refit_margin, "m",
             "each plane of a pair is refitted without the points this close to the line (0: no refit)");
    v.option("refit_margin_relative", refit_margin_relative, "",
             "or this fraction of the line's range, if larger");
    v.option("drop_unrefitted", drop_unrefitted, "",
             "drop a pair when either plane has too few points beyond the refit margin to be refitted");
    v.option("flat_test", flat_test, "", "each plane of a pair must be flat across the line over flatness.min_width beyond the margin");
    v.group("flatness", flatness, "the flatness test across an intersection line");
    v.option("min_apparent_width_deg", min_apparent_width_deg, "deg",
             "each plane of a pair must span at least this angle across the line as the LiDAR sees it (0: no test)");
    v.option("max_points", max_points, "points", "planes are fitted to a pseudo-random subset of at most this many points (0: all)");
    v.option("seed", seed, "", "subsampling and RANSAC streams derive from (seed, voxel)");
  }
};

struct DepthContinuousStats {
  std::size_t points_used = 0;      ///< after range filter and subsampling
  std::size_t voxels = 0;           ///< voxels with any point
  std::size_t voxels_fitted = 0;    ///< voxels with enough points for two planes
  std::size_t planes = 0;           ///< planes found in those
  std::size_t plane_pairs = 0;      ///< pairs inside the angle range
  std::size_t pairs_curved = 0;     ///< of those, dropped as too narrow or curved (flat_test)
  std::size_t pairs_edge_on = 0;    ///< of those, dropped with a face seen edge-on (min_apparent_width_deg)
  std::size_t pairs_unrefitted = 0; ///< of those, whose planes could not be refitted away from their line
  std::size_t samples_tested = 0;
  std::size_t samples_kept = 0;
  double voxelize_s = 0.0, planes_s = 0.0, edges_s = 0.0;  ///< wall time per stage
};

struct DepthContinuousResult {
  std::vector<LidarEdgePoint> points;  ///< type kDepthContinuous; order fixed (voxel key, pair, t)
  DepthContinuousStats stats;
};

/// Points outside [min_range, max_range] (max_range <= 0: no limit) or not finite are ignored.
/// direction = the line direction, normal = the normal of the plane that faces the ray more
/// squarely (oriented toward the sensor), range = |point|, intensity = mean of the support points.
DepthContinuousResult extractDepthContinuousEdges(const PointCloud& cloud,
                                                  const DepthContinuousOptions& options,
                                                  double min_range, double max_range);

}  // namespace mfcalib::calib
