#pragma once
// LiDAR edge points, as the three extractors produce them and the beam model and matcher use them.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace mfcalib::calib {

enum class EdgeType : int { kDepthContinuous = 0, kDepthDiscontinuous = 1, kIntensity = 2 };
constexpr int kNumEdgeTypes = 3;
std::string edgeTypeName(EdgeType t);  ///< "depth_continuous", "depth_discontinuous", "intensity"

struct LidarEdgePoint {
  Eigen::Vector3d point;       ///< LiDAR frame, metres (as extracted: still inflated for depth jumps)
  EdgeType type = EdgeType::kDepthContinuous;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< unit tangent of the 3D edge line (zero if unknown)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();     ///< N: normal of the (foreground) plane the edge lies on
  /// Depth-discontinuous only: unit vector perpendicular to the LiDAR ray, pointing from the
  /// foreground across the edge toward the background: the direction in which the beam inflates
  /// the foreground (the paper's V = N x L, Sec. III-C). Zero for the other types.
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();
  double range = 0.0;          ///< metres from the LiDAR origin
  double intensity = 0.0;      ///< mean intensity of the supporting points (0-255)
  // Depth-discontinuous only (0 when unknown): what the beam model needs to know which echo wins
  // at the edge. The foreground's intensity away from the edge (whole footprint on it), and the
  // range and intensity of the background just beyond it.
  double fg_intensity = 0.0;
  double bg_range = 0.0;
  double bg_intensity = 0.0;
  bool bg_absent = false;      ///< nothing returned beyond the edge (sky): only the detection threshold ends the foreground
  /// False for intensity edges that only the ground's incidence compensation reveals
  /// (spherical_edges.hpp): the calibrator finds the pose without them and then refines it with them.
  bool primary = true;
};

struct LidarEdges {
  std::vector<LidarEdgePoint> points;
  std::size_t count(EdgeType t) const;
};

}  // namespace mfcalib::calib
