#pragma once
// Pictures a person can judge a calibration by: LiDAR edge points (coloured by type) and the cloud
// (coloured by depth) projected on the image before and after, image edges and LiDAR edges in two
// colours with the match lines, and the cloud coloured from the image (a PLY to open in any viewer).
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "mfcalib/calib/registration/calibration_view.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::calib {

/// RGB per edge type: depth-continuous blue, depth-discontinuous red, intensity green (the paper's Fig. 3).
std::array<std::uint8_t, 3> edgeTypeColour(EdgeType t);

/// The image (darkened, RGB) with the points projected at T, coloured by type.
Image8 drawEdgeOverlay(const Image8& image, const std::vector<MatchPoint>& points, const CameraModel& camera,
                       const Isometry3d& T_camera_lidar);
/// The image (darkened, RGB) with up to max_points cloud points projected at T, coloured by depth (near red, far blue).
Image8 drawDepthOverlay(const Image8& image, const PointCloud& cloud, const CameraModel& camera,
                        const Isometry3d& T_camera_lidar, std::size_t max_points = 400000);
/// Black canvas: image edge pixels white-grey, projected LiDAR edge points orange, match lines from each
/// matched point to its line point q_i yellow.
Image8 drawMatches(const ImageEdges& edges, const std::vector<MatchPoint>& points, const MatchResult& matches,
                   const CameraModel& camera, const Isometry3d& T_camera_lidar);
/// Colour of each cloud point from the image at T (grey for points that do not project into the image);
/// `visible` counts those that do.
std::vector<std::array<std::uint8_t, 3>> colourFromImage(const PointCloud& cloud, const Image8& image, const CameraModel& camera,
                                                         const Isometry3d& T_camera_lidar, std::size_t* visible = nullptr);

/// Writes OUT/<prefix>overlay_edges_{initial,final}.png, overlay_depth_{initial,final}.png, matches.png and
/// colored_cloud.ply (the points the camera sees, when `cloud` is given) for one capture. Returns the paths written.
std::vector<std::filesystem::path> writePictures(const std::filesystem::path& out_dir, const std::string& prefix,
                                                 const Image8& image, const CalibrationView& view,
                                                 const ViewDiagnostics& diag, const PointCloud* cloud,
                                                 const Isometry3d& T_initial, const Isometry3d& T_final);

}  // namespace mfcalib::calib
