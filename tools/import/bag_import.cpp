#include "import/bag_import.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include "mfcalib/core/image_io.hpp"

#include "import/bag.hpp"
#include "import/camera_import.hpp"
#include "import/messages.hpp"
#include "import/model_guess.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib::bag {

namespace fs = std::filesystem;

void ImportOptions::check() const {
  if (!(seconds > 0.0) || !std::isfinite(seconds)) throw Error("import: --seconds must be positive", ExitCode::kUsage);
  if (!(start_s >= 0.0) || !std::isfinite(start_s)) throw Error("import: --start must be >= 0", ExitCode::kUsage);
  if (!(max_image_shift_px > 0.0)) throw Error("import: the image shift bound must be positive", ExitCode::kUsage);
  if (!lidar_model.empty() && lidar_model != "none") lidarModel(lidar_model);  // throws listing the names
}

std::string ImportResult::toJson() const {
  nlohmann::ordered_json j;
  j["bag"] = bag.string();
  j["bag_format"] = bag_format;
  j["lidar"] = {{"topic", lidar_topic}, {"type", lidar_type}, {"frame_id", lidar_frame}, {"messages", lidar_messages},
                {"points", points}, {"dropped_points", dropped_points}, {"fields", cloud_fields},
                {"ignored_fields", ignored_fields}, {"window_start_s", window_start_s}, {"integration_s", integration_s}};
  j["image"] = {{"topic", image_topic}, {"type", image_type}, {"encoding", image_encoding}, {"file", image_file},
                {"time_s", image_time_s}, {"frames_averaged", images_averaged}, {"max_shift_px", max_image_shift_px}};
  j["camera_info_topic"] = camera_info_topic;
  j["lidar_model"] = lidar_model;
  j["lidar_model_reason"] = lidar_model_reason;
  j["warnings"] = warnings;
  return j.dump(2) + "\n";
}

namespace {

std::string topicList(const Bag& bag) {
  std::string s;
  for (const auto& t : bag.topics()) s += (s.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  return s.empty() ? "none" : s;
}

// The topic to read for a role: the one named (checked), else the only one of that role.
const BagTopic& pickTopic(const Bag& bag, const std::string& named, TopicRole role, const char* flag, const char* kinds,
                          const std::string& near = "") {
  if (!named.empty()) {
    const BagTopic* t = bag.topic(named);
    if (!t) throw Error(bag.path(), "has no topic " + named + " (topics: " + topicList(bag) + ")");
    if (roleOfType(t->type) != role) throw Error(bag.path(), "topic " + named + " has type " + t->type + ", not " + kinds);
    if (t->count == 0) throw Error(bag.path(), "topic " + named + " has no messages");
    return *t;
  }
  std::vector<const BagTopic*> found;
  for (const auto& t : bag.topics())
    if (roleOfType(t.type) == role && t.count) found.push_back(&t);
  // Several CameraInfo topics: the one beside the image (/cam/camera_info for /cam/image_raw).
  if (found.size() > 1 && !near.empty()) {
    const std::string ns = near.substr(0, near.rfind('/') + 1);
    std::vector<const BagTopic*> beside;
    for (const auto* t : found)
      if (t->name.rfind(ns, 0) == 0) beside.push_back(t);
    if (beside.size() == 1) return *beside.front();
  }
  if (found.size() == 1) return *found.front();
  if (found.empty()) throw Error(bag.path(), std::string("has no ") + kinds + " topic (topics: " + topicList(bag) + ")");
  std::string names;
  for (const auto* t : found) names += (names.empty() ? "" : ", ") + t->name;
  throw Error(bag.path(), "has " + std::to_string(found.size()) + " " + kinds + " topics (" + names + "); choose one with " + flag,
              ExitCode::kUsage);
}

double secondsOf(std::int64_t ns) { return 1e-9 * static_cast<double>(ns); }

// A compressed frame's size, from the file itself (the message does not state it).
void imageFileSize(const ImageMessage& m, const fs::path& bag, const std::string& topic, int* width, int* height) {
  DecodedImage img;
  try {
    img = decodeImageBytes(m.file_bytes.data(), m.file_bytes.size());
  } catch (const Error&) {
    throw Error(bag, "topic " + topic + ": the CompressedImage's " + m.file_extension + " file does not decode");
  }
  *width = img.width;
  *height = img.height;
}

}  // namespace

ImportResult importBag(const fs::path& path, const fs::path& out_dir, const ImportOptions& o) {
  o.check();
  const auto bag = openBag(path);
  return importBag(*bag, out_dir, o);
}

namespace {

/// The LiDAR window: every message received in [begin, end), in one cloud.
PointCloud readLidarWindow(Bag& bag, const BagTopic& lidar, std::int64_t begin, std::int64_t end,
                           const ImportOptions& o, ImportResult* r, std::int64_t* first_t, std::int64_t* last_t) {
  const std::int64_t start = bag.startNs();
  PointCloud cloud;
  std::int64_t origin = 0;
  bag.read(lidar.name, begin, end, [&](std::int64_t t, const std::uint8_t* d, std::size_t n) {
    const std::string where = "topic " + lidar.name + ", message " + std::to_string(r->lidar_messages) + ": ";
    try {
      if (r->lidar_messages == 0) {
        origin = lidarTimeBase(lidar.type, d, n, bag.dialect());
        *first_t = t;
      }
      LidarMessage m = decodeLidar(lidar.type, d, n, bag.dialect(), origin);
      if (r->lidar_messages == 0) {
        r->lidar_frame = m.header.frame_id;
        r->ignored_fields = m.ignored_fields;
        cloud = std::move(m.cloud);
      } else {
        if (m.header.frame_id != r->lidar_frame)
          throw Error("frame '" + m.header.frame_id + "' differs from the first message's '" + r->lidar_frame +
                      "' (one cloud needs one frame)");
        cloud.append(m.cloud);
      }
      r->dropped_points += m.dropped;
    } catch (const Error& e) {
      throw Error(bag.path(), where + e.what());
    }
    *last_t = t;
    ++r->lidar_messages;
  });
  if (r->lidar_messages == 0)
    throw Error(bag.path(), "topic " + lidar.name + " has no message between " + std::to_string(o.start_s) + " s and " +
                                std::to_string(o.start_s + o.seconds) + " s after the bag's start (it spans " +
                                std::to_string(secondsOf(lidar.first_ns - start)) + "-" +
                                std::to_string(secondsOf(lidar.last_ns - start)) + " s)");
  if (cloud.empty()) throw Error(bag.path(), "topic " + lidar.name + ": the window's messages hold no valid point");
  r->points = cloud.size();
  // Covered time: the messages' span plus one message period (each message covers one period).
  r->integration_s = r->lidar_messages > 1 ? secondsOf(*last_t - *first_t) * static_cast<double>(r->lidar_messages) /
                                                 static_cast<double>(r->lidar_messages - 1)
                                           : o.seconds;
  r->integration_s = std::min(r->integration_s, o.seconds);
  if (r->integration_s < 0.9 * o.seconds) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "the LiDAR topic covers %.2f s of the %.2f s asked for", r->integration_s, o.seconds);
    r->warnings.push_back(buf);
  }
  r->cloud_fields = {"x", "y", "z"};
  if (cloud.hasIntensity()) r->cloud_fields.push_back("intensity");
  else r->warnings.push_back("the cloud has no intensity: only depth edges can be used");
  for (const auto& f : cloud.fields) r->cloud_fields.push_back(f.name);
  return cloud;
}

/// The intrinsics of the CameraInfo message nearest the chosen image, at the image's size.
CameraModel readIntrinsics(Bag& bag, const BagTopic& info, std::int64_t image_time_ns, int width, int height) {
  const std::vector<std::int64_t> info_times = bag.times(info.name);
  const std::int64_t info_t = *std::min_element(info_times.begin(), info_times.end(), [&](std::int64_t a, std::int64_t b) {
    return std::llabs(a - image_time_ns) < std::llabs(b - image_time_ns);
  });
  CameraModel camera;
  bool have_info = false;
  bag.read(info.name, info_t, info_t + 1, [&](std::int64_t, const std::uint8_t* d, std::size_t n) {
    if (have_info) return;
    try {
      camera = cameraFromInfo(decodeCameraInfo(d, n, bag.dialect()), width, height);
    } catch (const Error& e) {
      throw Error(bag.path(), "topic " + info.name + ": " + e.what());
    }
    have_info = true;
  });
  if (!have_info) throw Error(bag.path(), "topic " + info.name + ": the indexed CameraInfo message is missing");
  return camera;
}

/// The LiDAR model: named, none, or guessed from the cloud.
void chooseLidarModel(const PointCloud& cloud, const ImportOptions& o, ImportResult* r) {
  if (o.lidar_model == "none") {
    r->lidar_model_reason = "none asked for";
  } else if (!o.lidar_model.empty()) {
    r->lidar_model = o.lidar_model;
    r->lidar_model_reason = "given";
  } else {
    const ModelGuess g = guessLidarModel(cloud, r->integration_s);
    r->lidar_model = g.model;
    r->lidar_model_reason = g.reason;
    if (g.model.empty())
      r->warnings.push_back("no LiDAR model guessed (" + g.reason + "): the beam correction is off; name one with --lidar-model");
  }
}

}  // namespace

ImportResult importBag(Bag& bag, const fs::path& out_dir, const ImportOptions& o) {
  o.check();
  checkFolderReplaceable(out_dir, "capture.yaml");
  ImportResult r;
  r.bag = bag.path();
  r.capture_dir = out_dir;
  r.bag_format = bag.format();
  const BagTopic& lidar = pickTopic(bag, o.lidar_topic, TopicRole::kLidar, "--lidar-topic", "LiDAR (PointCloud2 or Livox CustomMsg)");
  const BagTopic& image = pickTopic(bag, o.image_topic, TopicRole::kImage, "--image-topic", "camera image (Image or CompressedImage)");
  const BagTopic& info =
      pickTopic(bag, o.camera_info_topic, TopicRole::kCameraInfo, "--camera-info-topic", "CameraInfo", image.name);
  r.lidar_topic = lidar.name;
  r.lidar_type = lidar.type;
  r.image_topic = image.name;
  r.image_type = image.type;
  r.camera_info_topic = info.name;

  const std::int64_t start = bag.startNs();
  const std::int64_t begin = start + static_cast<std::int64_t>(std::llround(o.start_s * 1e9));
  const std::int64_t end = begin + static_cast<std::int64_t>(std::llround(o.seconds * 1e9));
  r.window_start_s = o.start_s;
  std::int64_t first_t = 0, last_t = 0;
  const PointCloud cloud = readLidarWindow(bag, lidar, begin, end, o, &r, &first_t, &last_t);

  // The image nearest the window's middle, and its intrinsics.
  const ChosenImage chosen = chooseImage(bag, image.name, image.type, begin, end, first_t + (last_t - first_t) / 2, o);
  r.image_time_s = secondsOf(chosen.time_ns - start);
  r.images_averaged = chosen.averaged;
  r.max_image_shift_px = chosen.max_shift_px;
  r.image_encoding = chosen.image.encoding;
  int width = chosen.image.width, height = chosen.image.height;
  if (chosen.image.compressed()) imageFileSize(chosen.image, bag.path(), image.name, &width, &height);
  const CameraModel camera = readIntrinsics(bag, info, chosen.time_ns, width, height);
  chooseLidarModel(cloud, o, &r);

  // The capture folder is written whole (core/atomic_file.hpp): an import killed at any moment, or
  // one over an earlier import, never leaves this cloud beside another image.
  writeFolderAtomic(out_dir, "capture.yaml", [&](const fs::path& tmp) {
    writePcd(tmp / "cloud.pcd", cloud);
    r.image_file = writeImageFile(chosen.image, tmp);
    writeCameraYaml(tmp / "camera.yaml", camera);
    writeTextAtomic(tmp / "import.json", r.toJson());
    CaptureManifest m;
    m.dir = tmp;
    m.lidar_model = r.lidar_model;
    m.cloud = "cloud.pcd";
    m.image = r.image_file;
    m.camera = "camera.yaml";
    m.integration_time_s = r.integration_s;
    writeCaptureManifest(m);
  });
  return r;
}

}  // namespace mfcalib::bag
