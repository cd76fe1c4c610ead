#pragma once
// One simulated capture: load the glTF scene, scan it with the LiDAR (lidar_sim.hpp), render the
// camera image (camera_render.hpp), and write a capture folder in the core's format:
//
//   cloud.pcd          binary PCD: x y z intensity + label x0 y0 z0 xs ys zs object echoes
//                      return_index channel time (lidar_sim.hpp)
//   image.png          8-bit camera image            depth.exr / object_id.exr  ground truth
//   camera.yaml        intrinsics (core canonical)   ground_truth.yaml          exact T_camera_lidar
//   capture.yaml       the manifest (lidar_model set, integration time)
//   config.json        the effective configuration   simulation.json            counts and timings
//   top_view.png       the cloud from above, artefacts coloured by label (sim/top_view.hpp)
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/sim/camera_render.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/scene.hpp"

namespace mfcalib::sim {

struct SimulateCameraOptions {
  bool enabled = true;             ///< false: no image (the capture then has no image entry)
  std::string distortion = "plumb_bob";  ///< none | plumb_bob | rational_polynomial | equidistant
  int width = 1280, height = 1024;  ///< the paper's HIKVISION MV-CA013-A0UC
  /// Focal length in pixels; 0: from the scene's glTF camera (yfov) when it has one, else 900 px
  /// (about 71 x 59 degrees at 1280 x 1024, so the Avia's field covers the image).
  double focal_px = 0.0;
  /// Distortion coefficients in OpenCV order; empty = the documented defaults of the model:
  ///   plumb_bob            k1 -0.12  k2 0.06  p1 5e-4  p2 -3e-4  k3 0
  ///   rational_polynomial  k1 -0.12  k2 0.06  p1 5e-4  p2 -3e-4  k3 0  k4 0.02  k5 0  k6 0
  ///   equidistant          k1 0.02  k2 -0.005  k3 0.001  k4 0
  std::vector<double> coefficients;
  void check() const;
};

struct SimulateOptions {
  std::filesystem::path scene;       ///< .glb / .gltf
  std::filesystem::path rig_yaml;    ///< optional rig file (SceneLoadOptions::rig_yaml)
  std::filesystem::path output_dir;  ///< created if missing
  std::string lidar_model = "avia";  ///< key of the core's table
  LidarSimOptions lidar;             ///< integration_time_s default 10 s (paper: 30 s; --time 30)
  SimulateCameraOptions camera;
  CameraRenderOptions render;
  bool write_object_id = true;  ///< object_id.exr beside depth.exr
  /// Progress: stage ("load", "lidar", "camera", "write") and fraction in [0, 1]. May be empty.
  std::function<void(const std::string& stage, double fraction)> progress;
  /// Writes files of the caller's into the capture folder while it is written (as a whole, with
  /// the capture: a population member's scene and parameters). May be empty.
  std::function<void(const std::filesystem::path& dir)> extra_files;
  void check() const;  ///< throws mfcalib::Error
};

struct SimulateResult {
  std::filesystem::path capture_dir;
  std::string lidar_model;
  CameraModel camera;
  Isometry3d T_camera_lidar = Isometry3d::Identity();
  // LiDAR
  std::size_t points = 0;
  std::array<std::uint64_t, 4> label_counts{};
  std::uint64_t pulses = 0, pulses_no_echo = 0, rays_traced = 0;
  std::uint64_t pulses_refined = 0;  ///< traced again with edge_sub_rays (lidar_sim.hpp)
  std::uint64_t pulses_refined_settled = 0;  ///< of those, settled before all edge_sub_rays
  std::uint64_t edge_rays_traced = 0;  ///< of rays_traced, the refined pulses' edge sub-rays (lidar_sim.hpp)
  double lidar_seconds = 0.0, lidar_rays_per_second = 0.0, lidar_pulses_per_second = 0.0;
  LidarStageSeconds lidar_stages;  ///< thread-seconds per stage of the LiDAR (write: streaming cloud.pcd)
  // Camera
  std::size_t camera_rays = 0;
  double camera_seconds = 0.0;
  // Whole run
  double load_seconds = 0.0, write_seconds = 0.0, wall_seconds = 0.0;
  std::vector<std::string> warnings;  ///< the scene's warnings
  std::string toJson() const;
};

/// The camera model simulate() uses for these options (width, height, focal, distortion).
CameraModel makeSimulatedCamera(const SimulateCameraOptions& options, double scene_yfov_rad);

/// Runs the whole simulation and writes the capture folder. Throws mfcalib::Error.
SimulateResult simulateCapture(const SimulateOptions& options);

}  // namespace mfcalib::sim
