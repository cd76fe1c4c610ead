#pragma once
// Test helpers that write bags: the encoders of the five message types in both wire formats (the
// mirror of tools/import/wire.hpp, written from the formats' rules, not from the reader), a ROS 2
// sqlite3 bag writer (rosbag2's schema and metadata.yaml), and ROS 1 bags through rosbag_storage's
// own writer, with Debian's generated sensor_msgs types where they exist (so ROS's serializer, not
// ours, encodes those) and a raw message for the Livox CustomMsg.
#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud.hpp"

#ifdef MFCALIB_HAVE_ROSBAG
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#endif

namespace testbag {

enum class Wire { kRos1, kCdr };

class WireWriter {
 public:
  explicit WireWriter(Wire w) : w_(w) {
    if (w_ == Wire::kCdr) b_ = {0x00, 0x01, 0x00, 0x00};
  }
  void align(std::size_t n) {
    if (w_ != Wire::kCdr) return;
    while ((b_.size() - 4) % n) b_.push_back(0);
  }
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u32(std::uint32_t v) { raw(&v, 4, 4); }
  void i32(std::int32_t v) { raw(&v, 4, 4); }
  void u64(std::uint64_t v) { raw(&v, 8, 8); }
  void f32(float v) { raw(&v, 4, 4); }
  void f64(double v) { raw(&v, 8, 8); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + (w_ == Wire::kCdr ? 1 : 0)));
    b_.insert(b_.end(), s.begin(), s.end());
    if (w_ == Wire::kCdr) b_.push_back(0);
  }
  void bytes(const std::vector<std::uint8_t>& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    b_.insert(b_.end(), v.begin(), v.end());
  }
  void header(std::int64_t stamp_ns, const std::string& frame) {
    if (w_ == Wire::kRos1) u32(0);  // seq
    const auto sec = static_cast<std::uint32_t>(stamp_ns / 1000000000LL);
    u32(sec);
    u32(static_cast<std::uint32_t>(stamp_ns % 1000000000LL));
    str(frame);
  }
  std::vector<std::uint8_t> take() {
    if (w_ == Wire::kCdr)
      while (b_.size() % 4) b_.push_back(0);  // Fast-CDR pads the payload to 4 bytes
    return std::move(b_);
  }

 private:
  void raw(const void* p, std::size_t n, std::size_t a) {
    align(a);
    const auto* c = static_cast<const std::uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  Wire w_;
  std::vector<std::uint8_t> b_;
};

/// One LiDAR message's points: x y z, intensity (0-255), `channel` (Livox line), `time` (s).
inline std::vector<std::uint8_t> encodeCustomMsg(const mfcalib::PointCloud& c, std::int64_t stamp_ns, std::uint64_t timebase_ns,
                                                 Wire w, const std::string& frame = "livox_frame") {
  WireWriter o(w);
  o.header(stamp_ns, frame);
  o.u64(timebase_ns);
  o.u32(static_cast<std::uint32_t>(c.size()));
  o.u8(0);
  o.u8(0), o.u8(0), o.u8(0);
  o.u32(static_cast<std::uint32_t>(c.size()));
  const auto* ch = c.field("channel");
  const auto* t = c.field("time");
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double dt = t ? t->values[i] : 0.0;
    o.u32(static_cast<std::uint32_t>(std::llround(dt * 1e9)));
    o.f32(c.points[i].x()), o.f32(c.points[i].y()), o.f32(c.points[i].z());
    o.u8(static_cast<std::uint8_t>(c.intensity[i]));
    o.u8(static_cast<std::uint8_t>(i % 3 == 0 ? 16 : 0));  // tag: a return-number bit on some points
    o.u8(static_cast<std::uint8_t>(ch ? ch->values[i] : 0));
  }
  return o.take();
}

/// A Livox-driver-style PointCloud2: float32 x y z intensity, uint8 tag, uint8 line (point_step 18).
inline std::vector<std::uint8_t> encodePointCloud2(const mfcalib::PointCloud& c, std::int64_t stamp_ns, Wire w,
                                                   const std::string& frame = "livox_frame") {
  WireWriter o(w);
  o.header(stamp_ns, frame);
  o.u32(1);
  o.u32(static_cast<std::uint32_t>(c.size()));
  const struct { const char* name; std::uint32_t offset; std::uint8_t type; } fields[] = {
      {"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 12, 7}, {"tag", 16, 2}, {"line", 17, 2}};
  o.u32(6);
  for (const auto& f : fields) {
    o.str(f.name);
    o.u32(f.offset);
    o.u8(f.type);
    o.u32(1);
  }
  o.u8(0);  // little-endian
  o.u32(18);
  o.u32(static_cast<std::uint32_t>(18 * c.size()));
  std::vector<std::uint8_t> data(18 * c.size());
  const auto* ch = c.field("channel");
  for (std::size_t i = 0; i < c.size(); ++i) {
    const float v[4] = {c.points[i].x(), c.points[i].y(), c.points[i].z(), c.intensity[i]};
    std::memcpy(&data[18 * i], v, 16);
    data[18 * i + 16] = static_cast<std::uint8_t>(i % 3 == 0 ? 16 : 0);
    data[18 * i + 17] = static_cast<std::uint8_t>(ch ? ch->values[i] : 0);
  }
  o.bytes(data);
  o.u8(1);  // is_dense
  return o.take();
}

/// rgb8 or bgr8 (the channels swapped on the wire).
inline std::vector<std::uint8_t> encodeImage(const mfcalib::Image8& img, std::int64_t stamp_ns, Wire w, bool bgr,
                                             const std::string& frame = "camera") {
  WireWriter o(w);
  o.header(stamp_ns, frame);
  o.u32(static_cast<std::uint32_t>(img.height));
  o.u32(static_cast<std::uint32_t>(img.width));
  o.str(img.channels == 1 ? "mono8" : bgr ? "bgr8" : "rgb8");
  o.u8(0);
  o.u32(static_cast<std::uint32_t>(img.width * img.channels));
  std::vector<std::uint8_t> data = img.data;
  if (bgr && img.channels == 3)
    for (std::size_t i = 0; i + 2 < data.size(); i += 3) std::swap(data[i], data[i + 2]);
  o.bytes(data);
  return o.take();
}

inline std::vector<std::uint8_t> encodeCompressedImage(const std::vector<std::uint8_t>& file, const std::string& format,
                                                       std::int64_t stamp_ns, Wire w, const std::string& frame = "camera") {
  WireWriter o(w);
  o.header(stamp_ns, frame);
  o.str(format);
  o.bytes(file);
  return o.take();
}

inline std::vector<std::uint8_t> encodeCameraInfo(const mfcalib::CameraModel& c, std::int64_t stamp_ns, Wire w,
                                                  const std::string& frame = "camera") {
  WireWriter o(w);
  o.header(stamp_ns, frame);
  o.u32(static_cast<std::uint32_t>(c.height));
  o.u32(static_cast<std::uint32_t>(c.width));
  o.str(mfcalib::distortionModelName(c.model));
  o.u32(static_cast<std::uint32_t>(c.distortion.size()));
  for (double d : c.distortion) o.f64(d);
  const double K[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  for (double v : K) o.f64(v);
  const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (double v : R) o.f64(v);
  const double P[12] = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  for (double v : P) o.f64(v);
  o.u32(0), o.u32(0);                  // binning
  o.u32(0), o.u32(0), o.u32(0), o.u32(0), o.u8(0);  // roi
  return o.take();
}

inline std::vector<std::uint8_t> fileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A ROS 2 bag folder in sqlite3 storage: NAME/NAME_0.db3 and NAME/metadata.yaml.
class Ros2Writer {
 public:
  explicit Ros2Writer(const std::filesystem::path& dir) : dir_(dir) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    db_file_ = dir / (dir.filename().string() + "_0.db3");
    if (sqlite3_open(db_file_.c_str(), &db_) != SQLITE_OK) throw std::runtime_error("sqlite3_open");
    exec("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
         "INSERT INTO schema VALUES (3, 'humble');"
         "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
         "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
         "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
         "data BLOB NOT NULL);"
         "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
         "BEGIN;");
  }
  ~Ros2Writer() { close(); }
  int topic(const std::string& name, const std::string& type, const std::string& format = "cdr") {
    const int id = static_cast<int>(topics_.size()) + 1;
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db_, "INSERT INTO topics VALUES (?, ?, ?, ?, '')", -1, &st, nullptr);
    sqlite3_bind_int(st, 1, id);
    sqlite3_bind_text(st, 2, name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 4, format.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_step(st);
    sqlite3_finalize(st);
    topics_.push_back({name, type, 0});
    return id;
  }
  void write(int topic, std::int64_t t_ns, const std::vector<std::uint8_t>& data) {
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db_, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &st, nullptr);
    sqlite3_bind_int(st, 1, topic);
    sqlite3_bind_int64(st, 2, t_ns);
    sqlite3_bind_blob(st, 3, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(st) != SQLITE_DONE) throw std::runtime_error("sqlite3 insert");
    sqlite3_finalize(st);
    ++topics_[topic - 1].count;
    start_ = std::min(start_, t_ns);
    end_ = std::max(end_, t_ns);
  }
  /// Commits, closes and writes metadata.yaml (`compression`: as a compressed bag would state it).
  void close(const std::string& storage = "sqlite3", const std::string& compression = "") {
    if (!db_) return;
    exec("COMMIT;");
    sqlite3_close(db_);
    db_ = nullptr;
    std::ofstream m(dir_ / "metadata.yaml");
    m << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: " << storage << "\n"
      << "  duration:\n    nanoseconds: " << (end_ - start_) << "\n  starting_time:\n    nanoseconds_since_epoch: " << start_
      << "\n  message_count: " << total() << "\n  topics_with_message_count:\n";
    for (const auto& t : topics_)
      m << "    - topic_metadata:\n        name: " << t.name << "\n        type: " << t.type
        << "\n        serialization_format: cdr\n        offered_qos_profiles: \"\"\n      message_count: " << t.count << "\n";
    m << "  compression_format: \"" << compression << "\"\n  compression_mode: \"" << (compression.empty() ? "" : "MESSAGE")
      << "\"\n  relative_file_paths:\n    - " << db_file_.filename().string() << "\n";
  }
  const std::filesystem::path& dbFile() const { return db_file_; }

 private:
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string e = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error("sqlite3: " + e);
    }
  }
  std::uint64_t total() const {
    std::uint64_t n = 0;
    for (const auto& t : topics_) n += t.count;
    return n;
  }
  struct T {
    std::string name, type;
    std::uint64_t count;
  };
  std::filesystem::path dir_, db_file_;
  sqlite3* db_ = nullptr;
  std::vector<T> topics_;
  std::int64_t start_ = INT64_MAX, end_ = INT64_MIN;
};

#ifdef MFCALIB_HAVE_ROSBAG
/// A message given as its serialized bytes, with the type, MD5 and definition it claims.
struct RawMessage {
  std::string type, md5, definition;
  std::vector<std::uint8_t> bytes;
};

inline const char* kCustomMsgMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";
inline const char* kCustomMsgDefinition =
    "Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\nCustomPoint[] points\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"
    "================================================================================\n"
    "MSG: livox_ros_driver/CustomPoint\nuint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\n"
    "uint8 tag\nuint8 line\n";

inline RawMessage customMsg(std::vector<std::uint8_t> bytes) {
  return {"livox_ros_driver/CustomMsg", kCustomMsgMd5, kCustomMsgDefinition, std::move(bytes)};
}

inline ros::Time rosTime(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}
#endif

}  // namespace testbag

#ifdef MFCALIB_HAVE_ROSBAG
namespace ros::message_traits {
template <>
struct MD5Sum<testbag::RawMessage> {
  static const char* value(const testbag::RawMessage& m) { return m.md5.c_str(); }
};
template <>
struct DataType<testbag::RawMessage> {
  static const char* value(const testbag::RawMessage& m) { return m.type.c_str(); }
};
template <>
struct Definition<testbag::RawMessage> {
  static const char* value(const testbag::RawMessage& m) { return m.definition.c_str(); }
};
}  // namespace ros::message_traits
namespace ros::serialization {
template <>
struct Serializer<testbag::RawMessage> {
  template <typename Stream>
  inline static void write(Stream& stream, const testbag::RawMessage& m) {
    std::memcpy(stream.advance(static_cast<std::uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  inline static std::uint32_t serializedLength(const testbag::RawMessage& m) { return static_cast<std::uint32_t>(m.bytes.size()); }
};
}  // namespace ros::serialization
#endif
