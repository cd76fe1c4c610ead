#pragma once
// A rig's recording as message streams (LiDAR frames, camera frames, CameraInfo), and the bags that
// hold it: ROS 2 (sqlite3, CDR from bag_writer.hpp) and ROS 1 (rosbag_storage; sensor_msgs types
// serialized by ROS's own code). Five topics each: a Livox CustomMsg and a PointCloud2 of the same
// points, an Image and a CompressedImage of the same frame, and a CameraInfo.
#include <algorithm>
#include <cmath>

#include "bag_writer.hpp"

namespace testbag {

struct Topics {
  std::string custom = "/livox/lidar", points = "/livox/points", image = "/camera/image_raw",
              compressed = "/camera/image_raw/compressed", info = "/camera/camera_info";
};

struct RigStreams {
  std::vector<mfcalib::PointCloud> frames;  ///< x y z intensity channel, `time` relative to the frame's timebase
  std::vector<std::int64_t> frame_times_ns;  ///< receive time (= header stamp): the frame's end
  std::vector<std::uint64_t> timebases_ns;   ///< the frame's start (Livox timebase)
  mfcalib::Image8 image;                     ///< RGB
  std::vector<std::uint8_t> png;             ///< the same image as a PNG file
  std::vector<std::int64_t> image_times_ns;  ///< camera frames (all the same image) and CameraInfos
  mfcalib::CameraModel camera;
  /// The frames' points in bag order: what an import must give back.
  mfcalib::PointCloud concatenated() const {
    mfcalib::PointCloud c;
    for (const auto& f : frames) {
      mfcalib::PointCloud g;
      g.points = f.points;
      g.intensity = f.intensity;
      c.append(g);
    }
    return c;
  }
};

/// Splits `cloud` (with a `time` field in seconds from 0) into frames of `period_s`.
inline RigStreams makeStreams(const mfcalib::PointCloud& cloud, const mfcalib::Image8& image, std::vector<std::uint8_t> png,
                              const mfcalib::CameraModel& camera, std::int64_t t0_ns, double period_s = 0.1,
                              double camera_period_s = 0.1) {
  RigStreams s;
  s.image = image;
  s.png = std::move(png);
  s.camera = camera;
  const auto* t = cloud.field("time");
  const auto* ch = cloud.field("channel");
  double t_end = 0;
  for (double v : t->values) t_end = std::max(t_end, v);
  const int n = static_cast<int>(std::floor(t_end / period_s)) + 1;
  s.frames.resize(n);
  for (auto& f : s.frames) {
    f.addField("channel", mfcalib::FieldType::kU8);
    f.addField("time", mfcalib::FieldType::kF64);
  }
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int k = std::min(n - 1, static_cast<int>(std::floor(t->values[i] / period_s)));
    auto& f = s.frames[k];
    f.points.push_back(cloud.points[i]);
    f.intensity.push_back(cloud.intensity[i]);
    f.field("channel")->values.push_back(ch ? ch->values[i] : 0);
    f.field("time")->values.push_back(t->values[i] - k * period_s);
  }
  const auto ns = [](double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); };
  for (int k = 0; k < n; ++k) {
    s.timebases_ns.push_back(static_cast<std::uint64_t>(t0_ns + ns(k * period_s)));
    s.frame_times_ns.push_back(t0_ns + ns((k + 1) * period_s));
  }
  for (double c = 0; c <= n * period_s + 1e-9; c += camera_period_s) s.image_times_ns.push_back(t0_ns + ns(c));
  return s;
}

inline void writeRos2(const std::filesystem::path& dir, const RigStreams& s, const Topics& tp = {}) {
  Ros2Writer w(dir);
  const int custom = w.topic(tp.custom, "livox_ros_driver2/msg/CustomMsg");
  const int points = w.topic(tp.points, "sensor_msgs/msg/PointCloud2");
  const int image = w.topic(tp.image, "sensor_msgs/msg/Image");
  const int compressed = w.topic(tp.compressed, "sensor_msgs/msg/CompressedImage");
  const int info = w.topic(tp.info, "sensor_msgs/msg/CameraInfo");
  for (std::size_t k = 0; k < s.frames.size(); ++k) {
    w.write(custom, s.frame_times_ns[k], encodeCustomMsg(s.frames[k], s.frame_times_ns[k], s.timebases_ns[k], Wire::kCdr));
    w.write(points, s.frame_times_ns[k], encodePointCloud2(s.frames[k], s.frame_times_ns[k], Wire::kCdr));
  }
  for (const auto t : s.image_times_ns) {
    w.write(image, t, encodeImage(s.image, t, Wire::kCdr, /*bgr=*/false));
    w.write(compressed, t, encodeCompressedImage(s.png, "png", t, Wire::kCdr));
    w.write(info, t, encodeCameraInfo(s.camera, t, Wire::kCdr));
  }
  w.close();
}

#ifdef MFCALIB_HAVE_ROSBAG
inline void writeRos1(const std::filesystem::path& file, const RigStreams& s, rosbag::compression::CompressionType compression,
                      const Topics& tp = {}) {
  rosbag::Bag bag(file.string(), rosbag::bagmode::Write);
  bag.setCompression(compression);
  for (std::size_t k = 0; k < s.frames.size(); ++k) {
    const ros::Time t = rosTime(s.frame_times_ns[k]);
    bag.write(tp.custom, t, customMsg(encodeCustomMsg(s.frames[k], s.frame_times_ns[k], s.timebases_ns[k], Wire::kRos1)));
    // The same points as ROS's own PointCloud2, laid out as the Livox driver does.
    sensor_msgs::PointCloud2 pc;
    pc.header.stamp = t;
    pc.header.frame_id = "livox_frame";
    pc.height = 1;
    pc.width = static_cast<std::uint32_t>(s.frames[k].size());
    const struct { const char* name; std::uint32_t offset; std::uint8_t type; } fields[] = {
        {"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 12, 7}, {"tag", 16, 2}, {"line", 17, 2}};
    for (const auto& f : fields) {
      sensor_msgs::PointField pf;
      pf.name = f.name;
      pf.offset = f.offset;
      pf.datatype = f.type;
      pf.count = 1;
      pc.fields.push_back(pf);
    }
    pc.point_step = 18;
    pc.row_step = 18 * pc.width;
    pc.data.resize(pc.row_step);
    const auto& f = s.frames[k];
    for (std::size_t i = 0; i < f.size(); ++i) {
      const float v[4] = {f.points[i].x(), f.points[i].y(), f.points[i].z(), f.intensity[i]};
      std::memcpy(&pc.data[18 * i], v, 16);
      pc.data[18 * i + 16] = static_cast<std::uint8_t>(i % 3 == 0 ? 16 : 0);
      pc.data[18 * i + 17] = static_cast<std::uint8_t>(f.field("channel")->values[i]);
    }
    pc.is_dense = true;
    bag.write(tp.points, t, pc);
  }
  for (const auto tn : s.image_times_ns) {
    const ros::Time t = rosTime(tn);
    sensor_msgs::Image im;
    im.header.stamp = t;
    im.header.frame_id = "camera";
    im.height = static_cast<std::uint32_t>(s.image.height);
    im.width = static_cast<std::uint32_t>(s.image.width);
    im.encoding = "bgr8";  // ROS 1 cameras mostly publish bgr8: the import must swap it back
    im.step = static_cast<std::uint32_t>(3 * s.image.width);
    im.data = s.image.data;
    for (std::size_t i = 0; i + 2 < im.data.size(); i += 3) std::swap(im.data[i], im.data[i + 2]);
    bag.write(tp.image, t, im);
    sensor_msgs::CompressedImage ci;
    ci.header = im.header;
    ci.format = "rgb8; png compressed bgr8";
    ci.data = s.png;
    bag.write(tp.compressed, t, ci);
    sensor_msgs::CameraInfo info;
    info.header = im.header;
    info.height = static_cast<std::uint32_t>(s.camera.height);
    info.width = static_cast<std::uint32_t>(s.camera.width);
    info.distortion_model = mfcalib::distortionModelName(s.camera.model);
    info.D = s.camera.distortion;
    info.K = {s.camera.fx, 0, s.camera.cx, 0, s.camera.fy, s.camera.cy, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {s.camera.fx, 0, s.camera.cx, 0, 0, s.camera.fy, s.camera.cy, 0, 0, 0, 1, 0};
    bag.write(tp.info, t, info);
  }
  bag.close();
}
#endif

}  // namespace testbag
