#pragma once
// Private: the intensity-edge pixels of a spherical image (Sec. III-B). Canny on the mean-intensity
// image (holes filled from their neighbours, blurred), optionally after the ground-incidence
// compensation (ground_plane.hpp); an edge pixel is kept where its neighbourhood is planar and
// clear of depth edges. spherical_edges.cpp turns the pixels into 3D edge points.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "mfcalib/calib/lidar_edges/spherical_edges.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

namespace mfcalib::calib {

struct IntensityEdgePixels {
  cv::Mat mask;     ///< CV_8U, 255 at a kept edge pixel
  cv::Mat primary;  ///< empty: every edge is primary; else non-zero within a pixel of an edge of the undivided image
  std::vector<Eigen::Vector3f> normal;  ///< per pixel: the planar neighbourhood's normal, facing the sensor
};

/// `support`: pixels where edges may lie (CV_8U); `depth_mask`: depth-edge pixels (CV_8U), which
/// intensity edges keep o.depth_edge_clearance_px away from. Adds to the Canny and rejection counts
/// and the ground statistics of `st`.
IntensityEdgePixels findIntensityEdgePixels(const SphericalImage& img, const cv::Mat& support, const cv::Mat& depth_mask,
                                            const IntensityEdgeOptions& o, SphericalEdgeStats* st);

}  // namespace mfcalib::calib
