#pragma once
// Private: what the 2D detector of spherical_edges.cpp shares with the step that turns its edge
// pixels into 3D edge points (spherical_edge_points.cpp).
#include <Eigen/Core>
#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "lidar_edges/intensity_edge_pixels.hpp"
#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/spherical_edges.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

/// The spherical image with the options that judge it.
struct EdgeImage {
  const SphericalImage& img;
  const SphericalEdgeOptions& opt;
  int W, H;
  double thr(double d) const { return std::max(opt.depth.jump_min, opt.depth.jump_relative * d); }
  bool inside(int c, int r) const { return c >= 0 && r >= 0 && c < W && r < H; }
  Eigen::Vector3d fg(int p) const { return img.fg_centroid[p].cast<double>(); }
};

/// Depth-edge pixels: the foreground side of the jumps.
struct DepthJumps {
  cv::Mat mask;                                  ///< CV_8U, 255 at a depth-edge pixel
  std::vector<Eigen::Vector3f> toward_background;  ///< per pixel: sum of the bearings' steps to the farther neighbours
};

struct SphericalEdgePoints {
  std::vector<LidarEdgePoint> depth, intensity;  ///< each in row-major pixel order
};

/// One 3D edge point per labelled pixel of the edge chains (CV_32S, 0: none). `depth.mask` is the
/// depth-edge mask without its specks: its pixels do not count toward the foreground's intensity.
SphericalEdgePoints edgePointsOfChains(const EdgeImage& x, const cv::Mat& depth_chains, const cv::Mat& intensity_chains,
                                       const DepthJumps& depth, const IntensityEdgePixels& intensity);

}  // namespace mfcalib::calib
