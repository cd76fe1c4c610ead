#pragma once
// Depth-discontinuous and intensity-discontinuous edges from the LiDAR's spherical image
// (MFCalib Sec. III-C), as clean lines: thin, no specks, nothing at the borders of the scan.
//
// Depth jumps: a filled pixel is a depth-edge pixel when one of its 4-neighbours is farther by
// more than max(jump_min, jump_relative * range) and that neighbour is not the continuation of
// the same surface (a slanted plane seen at a grazing angle also jumps in range: the neighbour's
// point is tested against the line through the pixel and the pixel on its other side), and no
// 4-neighbour is nearer by as much. Only the FOREGROUND side is kept. The 4-neighbourhood makes
// the boundary one pixel thick.
//
// Intensity edges: Canny (OpenCV) on the mean-intensity image; a Canny pixel is an intensity edge
// when its neighbourhood is planar (PCA of the pixels' foreground centroids) and clear of depth
// edges, else dropped (the depth test owns depth jumps, including those between equally bright
// surfaces that Canny cannot see).
//
// Position of a depth-edge point: the mean of the `outermost_points` foreground points of the
// edge pixel that lie farthest along `outward`, moved out (angularly) to halfway between the
// outermost of them and the nearest background point beyond: the (inflated) edge lies somewhere in
// that gap, and its middle is the unbiased guess. On real Livox data these are inflation points,
// which the beam model (Sec. III-C, E_i = e_i V) then moves back. Intensity-edge point: the
// centroid of the pixel's points (on a plane, at pixel precision).
//
// Not physical, so not reported: boundaries against empty pixels (outside the field of view,
// beyond the end of the range, sky), and anything within border_margin_px of them.
#include <cstddef>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/ground_plane.hpp"
#include "mfcalib/calib/lidar_edges/ring_edges.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::calib {

struct DepthDiscontinuousOptions {
  bool enabled = true;
  double jump_min = 0.15;
  double jump_relative = 0.01;
  int outermost_points = 3;
  bool midpoint = true;
  /// Where fg and bg points interleave along outward (a detection near its threshold).
  bool overlap_boundary = true;
  int normal_window_px = 3;
  double planar_rms = 0.02;
  double planar_rms_relative = 0.002;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "extract depth-discontinuous edges (range jumps in the LiDAR image)");
    v.option("jump_min", jump_min, "m", "smallest range jump between neighbouring pixels");
    v.option("jump_relative", jump_relative, "", "the jump threshold grows with range: max(jump_min, this x range)");
    v.option("outermost_points", outermost_points, "points", "the edge point is the mean of this many outermost foreground points");
    v.option("midpoint", midpoint, "", "move it out to halfway between the outermost foreground and the nearest background point");
    v.option("overlap_boundary", overlap_boundary, "",
             "where foreground and background interleave, the edge is the boundary with the fewest points on the wrong side");
    v.option("normal_window_px", normal_window_px, "px", "radius of the window the foreground plane is fitted in (PCA)");
    v.option("planar_rms", planar_rms, "m", "the foreground window is planar when its PCA RMS is below this");
    v.option("planar_rms_relative", planar_rms_relative, "", "or below this times the range");
  }
};

struct IntensityEdgeOptions {
  bool enabled = true;  // switched off (with a warning) when the cloud has no intensity
  bool incidence_compensation = true;
  double min_cos_incidence = 0.1;  // 84 degrees
  GroundPlaneOptions ground;
  double canny_low = 30.0;
  double canny_high = 80.0;
  double blur_sigma_px = 1.0;
  int planar_window_px = 2;
  double planar_rms = 0.01;
  double planar_rms_relative = 0.002;
  int depth_edge_clearance_px = 2;
  /// There the division itself makes a step (groundBorder in ground_plane.hpp).
  int ground_border_clearance_px = 2;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "extract intensity-discontinuous edges (Canny on the LiDAR intensity image)");
    v.option("incidence_compensation", incidence_compensation, "", "on the ground plane, divide intensity by cos(incidence) before Canny");
    v.option("min_cos_incidence", min_cos_incidence, "", "floor of that cosine");
    v.group("ground", ground, "the ground plane of the incidence compensation (RANSAC on the LiDAR image)");
    v.option("canny_low", canny_low, "grey levels", "Canny low threshold on the 8-bit mean-intensity image (Sobel 3x3, L2)");
    v.option("canny_high", canny_high, "grey levels", "Canny high threshold");
    v.option("blur_sigma_px", blur_sigma_px, "px", "Gaussian blur before Canny (0: none)");
    v.option("planar_window_px", planar_window_px, "px", "radius of the planarity window");
    v.option("planar_rms", planar_rms, "m", "the window is planar when its PCA RMS is below this");
    v.option("planar_rms_relative", planar_rms_relative, "", "or below this times the range");
    v.option("depth_edge_clearance_px", depth_edge_clearance_px, "px", "intensity edges within this of a depth-edge pixel are dropped");
    v.option("ground_border_clearance_px", ground_border_clearance_px, "px",
             "edges the compensation adds are dropped within this of the ground's border (-1: kept)");
  }
};

struct SphericalEdgeOptions {
  SphericalImageOptions image;
  DepthDiscontinuousOptions depth;
  IntensityEdgeOptions intensity;
  RingEdgeOptions ring;
  int min_component_px = 10;
  int tangent_window_px = 3;
  int border_margin_px = 2;  // 1 row on ring grids
  void check() const;
  template <class V>
  void visit(V& v) {
    v.group("image", image, "the LiDAR image (spherical or ring grid) both depth and intensity edges are found in");
    v.group("depth", depth, "depth-discontinuous edges");
    v.group("intensity", intensity, "intensity-discontinuous edges");
    v.group("ring", ring, "edges along and across the rings of a spinning LiDAR (ring grids)");
    v.option("min_component_px", min_component_px, "px", "edge chains (8-connected, per type) shorter than this are specks");
    v.option("tangent_window_px", tangent_window_px, "px", "radius of the window for the edge tangent (PCA of edge points)");
    v.option("border_margin_px", border_margin_px, "px", "no edges this close to empty pixels");
  }
};

struct SphericalEdgeStats {
  ImageGrid grid = ImageGrid::kSpherical;
  bool rings_estimated = false;            ///< ring grid from elevation bands (no ring field)
  int width = 0, height = 0;
  std::size_t points_mapped = 0, filled_pixels = 0;
  std::size_t depth_pixels = 0;            ///< depth-edge pixels before the speck filter
  std::size_t depth_dropouts = 0;          ///< ring grid: depth candidates across a dropout (RingEdgeStats)
  std::size_t canny_pixels = 0;
  bool ground_found = false;               ///< a ground plane for the incidence compensation
  double ground_inlier_fraction = 0.0;     ///< of the sampled filled pixels, those on it
  std::size_t intensity_rejected_depth = 0;      ///< Canny pixels near a depth edge
  std::size_t intensity_rejected_nonplanar = 0;  ///< Canny pixels on a non-planar neighbourhood
  std::size_t intensity_rejected_ground_border = 0;  ///< compensation-only Canny pixels at the ground's border
  std::size_t speck_pixels = 0;            ///< pixels dropped with short components (both types)
  std::size_t depth_points = 0, intensity_points = 0;
  double image_s = 0.0, depth_s = 0.0, intensity_s = 0.0, points_s = 0.0;  ///< wall time
};

struct SphericalEdgeResult {
  std::vector<LidarEdgePoint> points;  ///< depth-discontinuous then intensity, each in row-major pixel order
  SphericalEdgeStats stats;
};

SphericalEdgeResult extractSphericalEdges(const PointCloud& cloud,
                                          const SphericalEdgeOptions& options, double min_range,
                                          double max_range);

}  // namespace mfcalib::calib
