#pragma once
// The registration's input and its per-capture diagnostics. A view is one capture made ready: its
// camera, its LiDAR edges, its image edges and its beam (pipeline.hpp prepares it from a capture
// folder; tests build it directly). Several views of one rig are registered jointly: every view
// adds its residuals to one shared T_camera_lidar.
#include <string>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/calib/registration/matcher.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::calib {

struct CalibrationView {
  std::string name;
  CameraModel camera;
  LidarEdges lidar_edges;
  ImageEdges image_edges;
  BeamModel beam;               ///< for the bias correction (a user-given beam.divergence_* overrides it)
  double range_sigma_m = 0.02;  ///< the LiDAR's range noise (noise.range_sigma_m >= 0 overrides it)
};

/// What the pictures and the coloured cloud need from a finished run (per view).
struct ViewDiagnostics {
  std::vector<MatchPoint> points;  ///< the used, bias-corrected points
  MatchResult matches;             ///< at the final pose
};

}  // namespace mfcalib::calib
