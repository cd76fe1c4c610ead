#pragma once
// A capture folder: what one calibration needs, described by a small manifest `capture.yaml`.
//
//   format: mfcalib-capture/1
//   lidar_model: avia            # key of core/lidar_model.hpp, or "custom" with beam: {...}
//   cloud: cloud.pcd             # any cloud the core reads (PCD, PLY, KITTI .bin)
//   image: image.png
//   camera: camera.yaml          # any intrinsics file the core reads
//   initial_extrinsic: initial.yaml       # optional: the guess to start from (CAD)
//   ground_truth: ground_truth.yaml       # optional: exact T_camera_lidar (simulated captures)
//   integration_time_s: 30       # optional, informative
//
// Paths are relative to the folder. The simulator writes it, the calibrator reads it, and a user can
// write one by hand. See docs/file-formats.md.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib {

struct CaptureManifest {
  std::filesystem::path dir;  ///< folder the relative paths resolve against
  std::string lidar_model;    ///< empty when unknown
  std::filesystem::path cloud, image, camera;
  std::optional<std::filesystem::path> initial_extrinsic, ground_truth;
  std::optional<double> integration_time_s;
  std::optional<BeamModel> custom_beam;  ///< when lidar_model is "custom"
};

/// Reads DIR/capture.yaml. Throws mfcalib::Error naming the file and the missing key.
CaptureManifest readCaptureManifest(const std::filesystem::path& dir);
/// Writes DIR/capture.yaml (relative paths), atomically.
void writeCaptureManifest(const CaptureManifest& manifest);

/// A capture loaded into memory, with the problems found while checking it.
struct Capture {
  CaptureManifest manifest;
  PointCloud cloud;
  std::size_t dropped_non_finite = 0;
  std::string cloud_format;
  std::vector<std::string> cloud_fields;
  int image_width = 0, image_height = 0, image_channels = 0;
  CameraFile camera;
  std::optional<Extrinsic> initial, ground_truth;
  /// Plain-language findings (image size disagrees with the intrinsics, no intensity, ...).
  std::vector<std::string> warnings;
};

struct CaptureLoadOptions {
  bool load_cloud = true;  ///< false: only count points (cheap `info`)
  void check() const {}
};

/// Loads and checks a capture. Errors (missing files, undecodable image) throw mfcalib::Error;
/// inconsistencies that a user may still want to see go into Capture::warnings.
Capture loadCapture(const CaptureManifest& manifest, const CaptureLoadOptions& options = {});

}  // namespace mfcalib
