#pragma once
// A capture folder: what one calibration needs, described by a small manifest `capture.yaml`.
//
//   format: mfcalib-capture/1
//   lidar_model: avia            # key of core/lidar_model.hpp, or "custom" with beam: {...}
//   cloud: cloud.pcd             # any cloud the core reads (PCD, PLY, KITTI .bin)
//   image: image.png             # optional (a LiDAR-only simulation), but a calibration needs it
//   camera: camera.yaml          # any intrinsics file the core reads
//   initial_extrinsic: initial.yaml       # optional: the guess to start from (CAD)
//   ground_truth: ground_truth.yaml       # optional: exact T_camera_lidar (simulated captures)
//   integration_time_s: 30       # optional, informative
//
// With lidar_model: custom, a beam map gives the divergence (BeamModel's fields):
//   beam: {divergence_vertical_deg: 0.28, divergence_horizontal_deg: 0.03, orientation_deg: 0,
//          divergence_is_fwhm: true}
//
// Paths are relative to the folder, or absolute. The simulator writes it, the calibrator reads it,
// and a user can write one by hand. See docs/file-formats.md.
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
  /// As written in the manifest (relative to dir, or absolute); open them through resolve().
  /// `image` is empty for a capture without one.
  std::filesystem::path cloud, image, camera;
  std::optional<std::filesystem::path> initial_extrinsic, ground_truth;
  std::optional<double> integration_time_s;
  std::optional<BeamModel> custom_beam;  ///< when lidar_model is "custom"
  std::vector<std::string> unknown_keys;  ///< keys readCaptureManifest() did not know (loadCapture warns)

  /// `p` against dir; absolute paths are returned unchanged.
  std::filesystem::path resolve(const std::filesystem::path& p) const;
};

/// Reads DIR/capture.yaml (DIR may also name the capture.yaml file itself). Throws mfcalib::Error
/// naming the file and the missing or malformed key.
CaptureManifest readCaptureManifest(const std::filesystem::path& dir);
/// Writes DIR/capture.yaml atomically. Paths inside DIR are written relative to it; others absolute.
void writeCaptureManifest(const CaptureManifest& manifest);

/// One extrinsic the capture carries, and how many cloud points it projects into the image
/// (a cheap plausibility check: an inverted or wrong-frame transform sees almost nothing).
struct ExtrinsicView {
  std::string source;            ///< "initial", "ground truth", "camera file"
  std::filesystem::path file;
  Extrinsic extrinsic;
  std::size_t points_in_image = 0;  ///< in front of the camera, in the image and the valid region
};

/// A capture loaded into memory, with the problems found while checking it.
struct Capture {
  CaptureManifest manifest;
  PointCloud cloud;
  std::size_t points_in_file = 0;
  std::size_t dropped_non_finite = 0;
  std::string cloud_format;
  std::vector<std::string> cloud_fields;
  int image_width = 0, image_height = 0, image_channels = 0;
  int image_bits = 8;
  std::string image_format;
  CameraFile camera;  ///< camera.camera has the image's size after loadCapture()
  int camera_stated_width = 0, camera_stated_height = 0;  ///< as the camera file says (0: not stated)
  std::string lidar_description;  ///< from the LiDAR model table, or "custom beam ..."
  std::optional<Extrinsic> initial, ground_truth;
  std::vector<ExtrinsicView> extrinsic_views;  ///< initial, ground truth, camera file (those present)
  /// Plain-language findings (image size disagrees with the intrinsics, no intensity, ...).
  std::vector<std::string> warnings;
  /// Plain-language facts that are not problems (size taken from the image, ...).
  std::vector<std::string> notes;
};

struct CaptureLoadOptions {
  bool load_cloud = true;  ///< false: skip the cloud (check only the image, camera and extrinsics)
  /// The cloud's fields to load besides x, y, z (PointCloudReadOptions::fields): unset loads all.
  /// The calibrator reads only "intensity" and its ring field (spherical image ring_field, "ring");
  /// Capture::cloud_fields still lists the file's fields.
  std::optional<std::vector<std::string>> cloud_fields = std::nullopt;
  /// Decode the whole image once (and drop the pixels), so that damage in the pixel data (a PNG
  /// whose compressed data is short, a truncated JPEG) is refused here, not accepted by a
  /// header-only look. false: the header only.
  bool decode_image = true;
  void check() const {}
};

/// Loads and checks a capture. Errors (missing files, undecodable image) throw mfcalib::Error;
/// inconsistencies that a user may still want to see go into Capture::warnings.
Capture loadCapture(const CaptureManifest& manifest, const CaptureLoadOptions& options = {});

/// What `mfcalib info` prints: points, fields, image, camera model, extrinsics (translation and
/// roll/pitch/yaw), warnings and notes; as plain text or as one JSON object (same content).
std::string formatCaptureSummary(const Capture& capture);
std::string captureSummaryJson(const Capture& capture);

}  // namespace mfcalib
