#pragma once
// `mfcalib import BAG -o CAPTURE`: a capture folder (docs/file-formats.md) from a recorded bag.
// The LiDAR topic's messages received in a window of `seconds` are accumulated into one cloud (in
// the LiDAR's own frame: the rig is assumed static, as for any single-shot calibration); the image
// is the camera frame received nearest the middle of the window, or the mean of the frames inside
// it after a check that the camera did not move; the intrinsics come from the CameraInfo nearest
// that image. Topics default to the only one of each kind the bag holds. The capture's LiDAR model
// is guessed from the cloud (model_guess.hpp) unless given.
//
// Written: cloud.pcd (x y z intensity + tag channel time for a Livox CustomMsg, + ring/channel/tag
// from a PointCloud2 that has them), image.png (or the CompressedImage's own JPEG/PNG bytes as
// image.jpg/png), camera.yaml, import.json (what was read and chosen), capture.yaml last: a folder
// with capture.yaml is complete. See docs/ros-bags.md.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mfcalib::bag {

class Bag;

struct ImportOptions {
  std::string lidar_topic, image_topic, camera_info_topic;  ///< empty: the only topic of that kind
  double seconds = 10.0;   ///< LiDAR accumulated, seconds
  double start_s = 0.0;    ///< window start, seconds after the bag's first message
  enum class ImageChoice { kNearest, kMean };
  ImageChoice image = ImageChoice::kNearest;
  /// kMean: the largest shift (pixels, phase correlation against the first frame) a frame may have;
  /// a larger one means the camera moved and no mean is written.
  double max_image_shift_px = 0.5;
  /// Empty: guessed; a key of the LiDAR model table; "none": the capture names no model.
  std::string lidar_model;
  void check() const;  ///< throws mfcalib::Error
};

struct ImportResult {
  std::filesystem::path bag, capture_dir;
  std::string bag_format;
  std::string lidar_topic, lidar_type, lidar_frame, image_topic, image_type, camera_info_topic;
  std::size_t lidar_messages = 0, points = 0, dropped_points = 0;
  std::vector<std::string> cloud_fields, ignored_fields;
  double window_start_s = 0.0;  ///< after the bag's first message
  double integration_s = 0.0;   ///< the LiDAR time actually covered
  double image_time_s = 0.0;    ///< the (first) image's receive time after the bag's first message
  int images_averaged = 1;
  double max_image_shift_px = 0.0;  ///< kMean: largest shift found
  std::string image_encoding, image_file;
  std::string lidar_model, lidar_model_reason;
  std::vector<std::string> warnings;
  std::string toJson() const;
};

ImportResult importBag(const std::filesystem::path& bag, const std::filesystem::path& out_dir, const ImportOptions& options);
ImportResult importBag(Bag& bag, const std::filesystem::path& out_dir, const ImportOptions& options);

/// `mfcalib info BAG`: format, duration, and per topic its type, role, message count, time span and rate.
std::string formatBagInfo(Bag& bag);
std::string bagInfoJson(Bag& bag);

}  // namespace mfcalib::bag
