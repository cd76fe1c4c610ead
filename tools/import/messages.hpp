#pragma once
// The few message types a LiDAR-camera rig's bag needs, decoded from either wire format (wire.hpp):
//   sensor_msgs/PointCloud2, livox_ros_driver/CustomMsg, livox_ros_driver2/CustomMsg   (the LiDAR)
//   sensor_msgs/Image, sensor_msgs/CompressedImage                                     (the camera)
//   sensor_msgs/CameraInfo                                                            (its intrinsics)
// ROS 2 names the same types with a /msg/ part (sensor_msgs/msg/Image); typeKey() drops it. A
// message that does not fit its type throws mfcalib::Error with the problem (the caller names the
// bag, topic and message).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "import/wire.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::bag {

/// "sensor_msgs/msg/Image" -> "sensor_msgs/Image"; other names unchanged.
std::string typeKey(const std::string& type);

enum class TopicRole { kNone, kLidar, kImage, kCameraInfo };
/// What a type is for: PointCloud2 and the Livox CustomMsgs are LiDAR, Image and CompressedImage
/// camera, CameraInfo the intrinsics; anything else kNone.
TopicRole roleOfType(const std::string& type);
const char* roleName(TopicRole role);  ///< "lidar", "image", "camera_info", "other"

/// A LiDAR message's points. Points at exactly (0, 0, 0) (Livox: no return) and non-finite ones
/// are dropped and counted. Fields besides xyz and intensity:
///   CustomMsg    tag (uint8), channel (uint8, Livox's `line`), time (float64 s since time_origin_ns)
///   PointCloud2  ring (uint16) when present, channel (uint8) from a Livox `line`, tag (uint8)
/// Intensity: CustomMsg's reflectivity; PointCloud2's `intensity`, else `reflectivity`.
struct LidarMessage {
  MessageHeader header;
  PointCloud cloud;
  std::size_t dropped = 0;             ///< zero or non-finite points
  std::vector<std::string> ignored_fields;  ///< PointCloud2 fields not kept (not an error)
  std::string source;                  ///< "livox CustomMsg" or "PointCloud2"
};
/// `time_origin_ns`: subtracted from CustomMsg point times (timebase + offset_time).
LidarMessage decodeLidar(const std::string& type, const std::uint8_t* data, std::size_t size, Dialect dialect,
                         std::int64_t time_origin_ns);
/// The sensor clock of a CustomMsg (its timebase) or a PointCloud2's stamp, in nanoseconds.
std::int64_t lidarTimeBase(const std::string& type, const std::uint8_t* data, std::size_t size, Dialect dialect);

/// A camera message. Raw images (Image) are decoded to 8- or 16-bit RGB/grey pixels; compressed
/// ones (CompressedImage) keep their file bytes (JPEG or PNG), so nothing is re-encoded.
struct ImageMessage {
  MessageHeader header;
  int width = 0, height = 0, channels = 0, bits = 8;  ///< raw images only
  std::vector<std::uint8_t> pixels;     ///< raw: row-major, interleaved, RGB order; 16-bit little-endian
  std::vector<std::uint8_t> file_bytes; ///< compressed: the JPEG or PNG file
  std::string file_extension;           ///< compressed: ".jpg" or ".png"
  std::string encoding;                 ///< as the message states it (Image.encoding, CompressedImage.format)
  bool compressed() const { return !file_bytes.empty(); }
};
ImageMessage decodeImage(const std::string& type, const std::uint8_t* data, std::size_t size, Dialect dialect);

struct CameraInfoMessage {
  MessageHeader header;
  std::uint32_t width = 0, height = 0;
  std::string distortion_model;
  std::vector<double> D;
  std::array<double, 9> K{}, R{};
  std::array<double, 12> P{};
  std::uint32_t binning_x = 0, binning_y = 0;
  std::uint32_t roi_x_offset = 0, roi_y_offset = 0, roi_height = 0, roi_width = 0;
  bool roi_do_rectify = false;
};
CameraInfoMessage decodeCameraInfo(const std::uint8_t* data, std::size_t size, Dialect dialect);

}  // namespace mfcalib::bag
