#include "import/messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mfcalib/core/error.hpp"

namespace mfcalib::bag {

std::string typeKey(const std::string& type) {
  const auto p = type.find("/msg/");
  return p == std::string::npos ? type : type.substr(0, p) + "/" + type.substr(p + 5);
}

TopicRole roleOfType(const std::string& type) {
  const std::string k = typeKey(type);
  if (k == "sensor_msgs/PointCloud2" || k == "livox_ros_driver/CustomMsg" || k == "livox_ros_driver2/CustomMsg")
    return TopicRole::kLidar;
  if (k == "sensor_msgs/Image" || k == "sensor_msgs/CompressedImage") return TopicRole::kImage;
  if (k == "sensor_msgs/CameraInfo") return TopicRole::kCameraInfo;
  return TopicRole::kNone;
}

const char* roleName(TopicRole role) {
  switch (role) {
    case TopicRole::kLidar: return "lidar";
    case TopicRole::kImage: return "image";
    case TopicRole::kCameraInfo: return "camera_info";
    default: return "other";
  }
}

namespace {

bool isCustomMsg(const std::string& type) { return typeKey(type).find("/CustomMsg") != std::string::npos; }

bool keepPoint(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) && !(p.x() == 0 && p.y() == 0 && p.z() == 0);
}

LidarMessage decodeCustomMsg(WireReader& r, std::int64_t time_origin_ns) {
  LidarMessage m;
  m.source = "livox CustomMsg";
  m.header = r.header();
  const std::uint64_t timebase = r.u64();
  r.u32();  // point_num: the array's own length is what is read
  r.u8();   // lidar_id
  r.bytes(3);  // rsvd
  const std::uint32_t n = r.sequence(19);
  PointCloud& c = m.cloud;
  c.reserve(n);
  c.intensity.reserve(n);
  // Add every field before taking references: addField may move the earlier ones.
  c.addField("tag", FieldType::kU8);
  c.addField("channel", FieldType::kU8);
  c.addField("time", FieldType::kF64);
  PointField& tag = *c.field("tag");
  PointField& channel = *c.field("channel");
  PointField& time = *c.field("time");
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t offset_time = r.u32();
    const float x = r.f32(), y = r.f32(), z = r.f32();
    const std::uint8_t reflectivity = r.u8(), t = r.u8(), line = r.u8();
    const Eigen::Vector3f p(x, y, z);
    if (!keepPoint(p)) {
      ++m.dropped;
      continue;
    }
    c.points.push_back(p);
    c.intensity.push_back(reflectivity);
    tag.values.push_back(t);
    channel.values.push_back(line);
    const std::int64_t ns = static_cast<std::int64_t>(timebase + offset_time) - time_origin_ns;
    time.values.push_back(1e-9 * static_cast<double>(ns));
  }
  r.expectEnd("CustomMsg");
  return m;
}

struct FieldDesc {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 0;
};

int datatypeSize(std::uint8_t t) {
  static const int sizes[9] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return t >= 1 && t <= 8 ? sizes[t] : 0;
}

double readValue(const std::uint8_t* p, std::uint8_t t) {
  switch (t) {
    case 1: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case 2: return *p;
    case 3: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case 4: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case 5: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case 6: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case 7: { float v; std::memcpy(&v, p, 4); return v; }
    default: { double v; std::memcpy(&v, p, 8); return v; }
  }
}

LidarMessage decodePointCloud2(WireReader& r) {
  LidarMessage m;
  m.source = "PointCloud2";
  m.header = r.header();
  const std::uint32_t height = r.u32(), width = r.u32();
  std::vector<FieldDesc> fields(r.sequence(13));
  for (auto& f : fields) {
    f.name = r.string();
    f.offset = r.u32();
    f.datatype = r.u8();
    f.count = r.u32();
  }
  const bool big_endian = r.boolean();
  const std::uint32_t point_step = r.u32(), row_step = r.u32();
  const std::uint32_t bytes = r.sequence(1);
  const std::uint8_t* data = r.bytes(bytes);
  r.boolean();  // is_dense: non-finite points are dropped either way
  r.expectEnd("PointCloud2");
  if (big_endian) throw Error("big-endian PointCloud2 data is not read");
  if (static_cast<std::uint64_t>(width) * point_step > row_step)
    throw Error("PointCloud2 row_step " + std::to_string(row_step) + " is less than width x point_step");
  if (static_cast<std::uint64_t>(height) * row_step > bytes)
    throw Error("PointCloud2 holds " + std::to_string(bytes) + " bytes, less than height x row_step");

  const auto find = [&](std::initializer_list<const char*> names) -> const FieldDesc* {
    for (const char* n : names)
      for (const auto& f : fields)
        if (f.name == n) return &f;
    return nullptr;
  };
  for (const auto& f : fields) {
    const int s = datatypeSize(f.datatype);
    if (s == 0) throw Error("PointCloud2 field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    if (f.count != 1 && (f.name == "x" || f.name == "y" || f.name == "z"))
      throw Error("PointCloud2 field '" + f.name + "' has count " + std::to_string(f.count) + ", expected 1");
    if (static_cast<std::uint64_t>(f.offset) + static_cast<std::uint64_t>(s) * std::max<std::uint32_t>(f.count, 1) > point_step)
      throw Error("PointCloud2 field '" + f.name + "' lies beyond point_step " + std::to_string(point_step));
  }
  const FieldDesc* x = find({"x"});
  const FieldDesc* y = find({"y"});
  const FieldDesc* z = find({"z"});
  if (!x || !y || !z) throw Error("PointCloud2 has no x, y and z fields");
  for (const FieldDesc* f : {x, y, z})
    if (f->datatype != 7 && f->datatype != 8)
      throw Error("PointCloud2 field '" + f->name + "' is not float32 or float64");
  const FieldDesc* intensity = find({"intensity", "reflectivity"});
  const FieldDesc* ring = find({"ring"});
  const FieldDesc* line = find({"line"});
  const FieldDesc* tag = find({"tag"});
  for (const auto& f : fields)
    if (&f != x && &f != y && &f != z && &f != intensity && &f != ring && &f != line && &f != tag)
      m.ignored_fields.push_back(f.name);

  PointCloud& c = m.cloud;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  c.reserve(n);
  if (intensity) c.intensity.reserve(n);
  if (ring) c.addField("ring", FieldType::kU16);
  if (line) c.addField("channel", FieldType::kU8);
  if (tag) c.addField("tag", FieldType::kU8);
  PointField* ring_f = c.field("ring");  // taken after every addField, which may move them
  PointField* channel_f = c.field("channel");
  PointField* tag_f = c.field("tag");
  for (std::uint32_t row = 0; row < height; ++row)
    for (std::uint32_t col = 0; col < width; ++col) {
      const std::uint8_t* p = data + static_cast<std::size_t>(row) * row_step + static_cast<std::size_t>(col) * point_step;
      const Eigen::Vector3f q(static_cast<float>(readValue(p + x->offset, x->datatype)),
                              static_cast<float>(readValue(p + y->offset, y->datatype)),
                              static_cast<float>(readValue(p + z->offset, z->datatype)));
      const float i = intensity ? static_cast<float>(readValue(p + intensity->offset, intensity->datatype)) : 0.f;
      if (!keepPoint(q) || !std::isfinite(i)) {
        ++m.dropped;
        continue;
      }
      c.points.push_back(q);
      if (intensity) c.intensity.push_back(i);
      // Integer fields outside their kept type's range are clamped rather than refused: a ring
      // or line number is small on every sensor these types come from.
      if (ring_f) ring_f->values.push_back(std::clamp(readValue(p + ring->offset, ring->datatype), 0.0, 65535.0));
      if (channel_f) channel_f->values.push_back(std::clamp(readValue(p + line->offset, line->datatype), 0.0, 255.0));
      if (tag_f) tag_f->values.push_back(std::clamp(readValue(p + tag->offset, tag->datatype), 0.0, 255.0));
    }
  return m;
}

}  // namespace

LidarMessage decodeLidar(const std::string& type, const std::uint8_t* data, std::size_t size, Dialect dialect,
                         std::int64_t time_origin_ns) {
  WireReader r(data, size, dialect);
  if (isCustomMsg(type)) return decodeCustomMsg(r, time_origin_ns);
  if (typeKey(type) == "sensor_msgs/PointCloud2") return decodePointCloud2(r);
  throw Error("type " + type + " is not a LiDAR message (PointCloud2 or Livox CustomMsg)");
}

std::int64_t lidarTimeBase(const std::string& type, const std::uint8_t* data, std::size_t size, Dialect dialect) {
  WireReader r(data, size, dialect);
  const MessageHeader h = r.header();
  if (isCustomMsg(type)) return static_cast<std::int64_t>(r.u64());
  return h.stamp.ns();
}

namespace {

ImageMessage decodeRawImage(WireReader& r) {
  ImageMessage m;
  m.header = r.header();
  const std::uint32_t height = r.u32(), width = r.u32();
  m.encoding = r.string();
  const bool big_endian = r.boolean();
  const std::uint32_t step = r.u32();
  const std::uint32_t bytes = r.sequence(1);
  const std::uint8_t* data = r.bytes(bytes);
  r.expectEnd("Image");
  // Source layout: channels and bytes per channel; `order` maps output channel -> source channel.
  int src_channels = 0, depth = 1;
  std::vector<int> order;
  const std::string& e = m.encoding;
  if (e == "mono8" || e == "8UC1") { src_channels = 1; order = {0}; }
  else if (e == "mono16" || e == "16UC1") { src_channels = 1; depth = 2; order = {0}; }
  else if (e == "rgb8") { src_channels = 3; order = {0, 1, 2}; }
  else if (e == "bgr8" || e == "8UC3") { src_channels = 3; order = {2, 1, 0}; }
  else if (e == "rgba8") { src_channels = 4; order = {0, 1, 2}; }
  else if (e == "bgra8" || e == "8UC4") { src_channels = 4; order = {2, 1, 0}; }
  else if (e == "rgb16") { src_channels = 3; depth = 2; order = {0, 1, 2}; }
  else if (e == "bgr16") { src_channels = 3; depth = 2; order = {2, 1, 0}; }
  else
    throw Error("image encoding '" + e + "' is not read (mono8, mono16, rgb8, bgr8, rgba8, bgra8, rgb16, bgr16 are; "
                "Bayer and YUV images need debayering first)");
  if (width == 0 || height == 0) throw Error("image is empty (" + std::to_string(width) + "x" + std::to_string(height) + ")");
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(width) * src_channels * depth;
  if (step < row_bytes) throw Error("image step " + std::to_string(step) + " is less than a row of " + e + " pixels");
  if (static_cast<std::uint64_t>(step) * height > bytes)
    throw Error("image holds " + std::to_string(bytes) + " bytes, less than height x step");
  m.width = static_cast<int>(width);
  m.height = static_cast<int>(height);
  m.channels = static_cast<int>(order.size());
  m.bits = 8 * depth;
  m.pixels.resize(static_cast<std::size_t>(width) * height * m.channels * depth);
  std::uint8_t* out = m.pixels.data();
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint8_t* row = data + static_cast<std::size_t>(y) * step;
    for (std::uint32_t x = 0; x < width; ++x)
      for (int c : order) {
        const std::uint8_t* s = row + (static_cast<std::size_t>(x) * src_channels + c) * depth;
        if (depth == 1) {
          *out++ = s[0];
        } else {  // kept little-endian
          *out++ = big_endian ? s[1] : s[0];
          *out++ = big_endian ? s[0] : s[1];
        }
      }
  }
  return m;
}

ImageMessage decodeCompressedImage(WireReader& r) {
  ImageMessage m;
  m.header = r.header();
  m.encoding = r.string();
  const std::uint32_t bytes = r.sequence(1);
  const std::uint8_t* data = r.bytes(bytes);
  r.expectEnd("CompressedImage");
  if (m.encoding.find("compressedDepth") != std::string::npos)
    throw Error("CompressedImage format '" + m.encoding + "' (a depth image) is not a camera image");
  static const std::uint8_t jpeg[3] = {0xFF, 0xD8, 0xFF}, png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes >= 3 && std::memcmp(data, jpeg, 3) == 0) m.file_extension = ".jpg";
  else if (bytes >= 8 && std::memcmp(data, png, 8) == 0) m.file_extension = ".png";
  else throw Error("CompressedImage format '" + m.encoding + "' holds neither a JPEG nor a PNG file");
  m.file_bytes.assign(data, data + bytes);
  return m;
}

}  // namespace

ImageMessage decodeImage(const std::string& type, const std::uint8_t* data, std::size_t size, Dialect dialect) {
  WireReader r(data, size, dialect);
  const std::string k = typeKey(type);
  if (k == "sensor_msgs/Image") return decodeRawImage(r);
  if (k == "sensor_msgs/CompressedImage") return decodeCompressedImage(r);
  throw Error("type " + type + " is not a camera image (Image or CompressedImage)");
}

CameraInfoMessage decodeCameraInfo(const std::uint8_t* data, std::size_t size, Dialect dialect) {
  WireReader r(data, size, dialect);
  CameraInfoMessage m;
  m.header = r.header();
  m.height = r.u32();
  m.width = r.u32();
  m.distortion_model = r.string();
  m.D.resize(r.sequence(8));
  for (double& d : m.D) d = r.f64();
  for (double& k : m.K) k = r.f64();
  for (double& v : m.R) v = r.f64();
  for (double& v : m.P) v = r.f64();
  m.binning_x = r.u32();
  m.binning_y = r.u32();
  m.roi_x_offset = r.u32();
  m.roi_y_offset = r.u32();
  m.roi_height = r.u32();
  m.roi_width = r.u32();
  m.roi_do_rectify = r.boolean();
  r.expectEnd("CameraInfo");
  return m;
}

}  // namespace mfcalib::bag
