#pragma once
// The three kinds of LiDAR edges of MFCalib (Sec. III-C), in the LiDAR frame:
//  - depth-continuous (planes meeting: depth_continuous_edges.hpp),
//  - depth-discontinuous and intensity-discontinuous (the spherical image: spherical_edges.hpp),
// found by the paper's two independent paths (run one after the other) and merged. Each kind
// can be switched off for ablation.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "mfcalib/calib/lidar_edges/depth_continuous_edges.hpp"
#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/spherical_edges.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::calib {

struct LidarEdgeOptions {
  double min_range = 0.1;  // Livox writes no-returns as 0,0,0
  double max_range = 0.0;
  std::size_t min_points = 1000;
  DepthContinuousOptions depth_continuous;
  SphericalEdgeOptions spherical;
  void check() const;  ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.option("min_range", min_range, "m", "nearer points are ignored");
    v.option("max_range", max_range, "m", "farther points are ignored (0: no limit)");
    v.option("min_points", min_points, "points", "fewer valid points in a cloud: an input error");
    v.group("depth_continuous", depth_continuous, "depth-continuous edges: plane-plane intersections in voxels (Sec. III-B)");
    v.group("spherical", spherical, "depth- and intensity-discontinuous edges from the LiDAR image (Sec. III-B)");
  }
};

/// Wall time per stage, seconds (the two paths run one after the other).
struct LidarEdgeTimings {
  double total_s = 0.0;
  double depth_continuous_s = 0.0;  ///< = voxelize + planes + lines
  double voxelize_s = 0.0, planes_s = 0.0, lines_s = 0.0;
  double spherical_s = 0.0;         ///< = image + depth + intensity + points
  double image_s = 0.0, depth_discontinuous_s = 0.0, intensity_s = 0.0, points_s = 0.0;
};

struct LidarEdgeResult {
  LidarEdges edges;   ///< depth-continuous, then depth-discontinuous, then intensity; fixed order
  std::array<std::size_t, kNumEdgeTypes> counts{};  ///< indexed by EdgeType
  std::size_t input_points = 0;
  std::size_t nonfinite_points = 0;    ///< NaN/Inf, ignored
  std::size_t out_of_range_points = 0; ///< outside [min_range, max_range], ignored
  std::size_t planes_found = 0;        ///< voxel planes (depth-continuous path)
  bool intensity_available = false;
  bool intensity_used = false;
  DepthContinuousStats depth_continuous;
  SphericalEdgeStats spherical;
  LidarEdgeTimings timings;
  std::vector<std::string> warnings;   ///< plain language: "no intensity: ...", "no edges of ..."
  std::size_t count(EdgeType t) const { return counts[static_cast<int>(t)]; }
};

/// Throws mfcalib::Error("point cloud", ...) for an empty cloud, inconsistent fields, or fewer
/// than options.min_points valid points. A cloud without intensity still gives depth edges (the
/// intensity kind is switched off and a warning says so).
LidarEdgeResult extractLidarEdges(const PointCloud& cloud, const LidarEdgeOptions& options);

}  // namespace mfcalib::calib
