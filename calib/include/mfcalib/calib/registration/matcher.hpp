#pragma once
// Edge matching (Sec. III-D-1): each LiDAR edge point, bias-corrected (P_i - E_i), is projected with the
// current extrinsic through the full camera model (Eqs. 1-2); its kappa nearest image edge pixels define a
// line (point q_i, normal n_i) by PCA. A pair is kept when the neighbourhood is line-like, the line agrees
// with the LiDAR edge's projected 3D direction, and the point lies within the current match distance.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

struct MatcherOptions {
  int kappa = 6;
  double max_line_ratio = 0.15;
  double min_line_extent_px = 1.0;
  double max_angle_deg = 25.0;
  double border_margin_px = 2.0;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("kappa", kappa, "pixels", "nearest image-edge pixels fitted to a line per LiDAR point (the paper's kappa)");
    v.option("max_line_ratio", max_line_ratio, "",
             "reject neighbourhoods whose eigenvalue ratio lambda_min / lambda_max is above this (not line-like)");
    v.option("min_line_extent_px", min_line_extent_px, "px", "reject neighbourhoods whose 1-sigma spread along the line is below this");
    v.option("max_angle_deg", max_angle_deg, "deg", "reject pairs whose image line and projected LiDAR edge direction differ more");
    v.option("border_margin_px", border_margin_px, "px", "points must project this far inside the image and its valid region");
  }
};

/// A LiDAR edge point prepared for matching: the bias-corrected position P_i - E_i (LiDAR frame, m).
struct MatchPoint {
  Eigen::Vector3d P = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< unit 3D edge tangent, zero if unknown
  EdgeType type = EdgeType::kDepthContinuous;
  int source = -1;  ///< index into the view's LidarEdges
};

struct EdgeMatch {
  int point = -1;              ///< index into the MatchPoint list
  EdgeType type = EdgeType::kDepthContinuous;
  Eigen::Vector2d q = Eigen::Vector2d::Zero();  ///< a point on the image edge line (mean of the neighbours), px
  Eigen::Vector2d n = Eigen::Vector2d::Zero();  ///< unit normal of the image edge line
  double distance_px = 0.0;    ///< n^T (p - q) at the matching pose, px (signed)
};

/// Why points were not matched, per edge type.
struct MatchCounts {
  std::size_t points = 0;        ///< points offered
  std::size_t outside = 0;       ///< behind the camera, outside the image or the distortion's valid region
  std::size_t no_neighbours = 0; ///< fewer than kappa edge pixels within reach
  std::size_t not_line = 0;      ///< neighbourhood not line-like
  std::size_t direction = 0;     ///< image line and LiDAR edge direction disagree
  std::size_t too_far = 0;       ///< farther than the match distance
  std::size_t matched = 0;
};

struct MatchResult {
  std::vector<EdgeMatch> matches;
  std::array<MatchCounts, kNumEdgeTypes> counts{};
  std::size_t total() const { return matches.size(); }
};

/// Matches every point against the image edges at pose T_camera_lidar, keeping pairs within
/// max_distance_px of the fitted line. Deterministic; single-threaded (it is not the bottleneck).
MatchResult matchEdges(const std::vector<MatchPoint>& points, const CameraModel& camera, const ImageEdges& edges,
                       const Isometry3d& T_camera_lidar, double max_distance_px, const MatcherOptions& options);

}  // namespace mfcalib::calib
