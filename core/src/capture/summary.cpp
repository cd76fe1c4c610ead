// The summary `mfcalib info` prints, as text or JSON. Both are rendered from one JSON tree so that
// they always hold the same facts.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "camera/readers.hpp"
#include "mfcalib/core/capture.hpp"

namespace mfcalib {

namespace {

using Json = nlohmann::ordered_json;

constexpr double kDeg = 180.0 / M_PI;

std::string thousands(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

Json poseJson(const Isometry3d& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector3d rpy = rpyFromRotation(T.linear()) * kDeg;
  return {{"translation_m", {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}}},
          {"rpy_deg", {{"roll", rpy.x()}, {"pitch", rpy.y()}, {"yaw", rpy.z()}}}};
}

Json extrinsicJson(const ExtrinsicView& v, bool have_cloud) {
  const Isometry3d& T = v.extrinsic.T_camera_lidar;
  Json j;
  j["source"] = v.source;
  j["file"] = v.file.string();
  j["format"] = v.extrinsic.format;
  j["T_camera_lidar"] = poseJson(T);
  j["T_lidar_camera"] = poseJson(T.inverse());
  j["rotation_angle_deg"] = so3Log(T.linear()).norm() * kDeg;
  if (have_cloud) j["points_in_image"] = v.points_in_image;
  return j;
}

Json summaryJson(const Capture& c) {
  const CaptureManifest& m = c.manifest;
  Json j;
  j["dir"] = m.dir.string();
  j["lidar_model"] = m.lidar_model;
  j["lidar_description"] = c.lidar_description;
  if (m.integration_time_s) j["integration_time_s"] = *m.integration_time_s;
  Json cloud;
  cloud["file"] = m.resolve(m.cloud).string();
  if (!c.cloud_format.empty()) {
    cloud["format"] = c.cloud_format;
    cloud["points_in_file"] = c.points_in_file;
    cloud["points"] = c.cloud.size();
    cloud["dropped_non_finite"] = c.dropped_non_finite;
    cloud["fields"] = c.cloud_fields;
    cloud["has_intensity"] = c.cloud.hasIntensity();
  }
  j["cloud"] = cloud;
  if (m.image.empty())
    j["image"] = nullptr;
  else
    j["image"] = {{"file", m.resolve(m.image).string()}, {"width", c.image_width}, {"height", c.image_height},
                  {"channels", c.image_channels},         {"bits", c.image_bits},   {"format", c.image_format}};
  const CameraModel& cam = c.camera.camera;
  Json camera;
  camera["file"] = m.resolve(m.camera).string();
  camera["format"] = c.camera.format;
  camera["model"] = distortionModelName(cam.model);
  camera["width"] = cam.width;
  camera["height"] = cam.height;
  camera["size_stated"] = c.camera.size_known;
  if (c.camera.size_known) camera["stated_size"] = {c.camera_stated_width, c.camera_stated_height};
  camera["fx"] = cam.fx;
  camera["fy"] = cam.fy;
  camera["cx"] = cam.cx;
  camera["cy"] = cam.cy;
  Json dist = Json::object();
  const auto names = detail::distortionNames(cam.model);
  for (std::size_t i = 0; i < names.size() && i < cam.distortion.size(); ++i) dist[names[i]] = cam.distortion[i];
  camera["distortion"] = dist;
  j["camera"] = camera;
  Json ext = Json::array();
  for (const auto& v : c.extrinsic_views) ext.push_back(extrinsicJson(v, !c.cloud.empty()));
  j["extrinsics"] = ext;
  j["warnings"] = c.warnings;
  j["notes"] = c.notes;
  return j;
}

std::string num(const Json& v) {
  if (v.is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.10g", v.get<double>());
    return buf;
  }
  return v.dump();
}

}  // namespace

std::string captureSummaryJson(const Capture& capture) { return summaryJson(capture).dump(2) + "\n"; }

std::string formatCaptureSummary(const Capture& c) {
  const Json j = summaryJson(c);
  std::ostringstream os;
  const std::string pad = "            ";
  os << "capture     " << (j["dir"].get<std::string>().empty() ? "(loose files)" : j["dir"].get<std::string>()) << "\n";
  os << "lidar       "
     << (c.manifest.lidar_model.empty() ? "not named" : c.manifest.lidar_model + " (" + c.lidar_description + ")") << "\n";
  const Json& cloud = j["cloud"];
  os << "cloud       " << cloud["file"].get<std::string>();
  if (cloud.contains("format")) {
    os << " (" << cloud["format"].get<std::string>() << ")\n"
       << pad << thousands(c.cloud.size()) << " points";
    if (c.dropped_non_finite > 0)
      os << " (" << thousands(c.points_in_file) << " in the file, " << thousands(c.dropped_non_finite)
         << " dropped: NaN/Inf)";
    os << "\n" << pad << "fields:";
    for (const auto& f : c.cloud_fields) os << " " << f;
    os << "\n";
  } else {
    os << " (not loaded)\n";
  }
  if (j["image"].is_null())
    os << "image       none\n";
  else
    os << "image       " << j["image"]["file"].get<std::string>() << "\n"
       << pad << c.image_width << "x" << c.image_height << ", " << c.image_channels << " channel"
       << (c.image_channels == 1 ? "" : "s") << ", " << c.image_bits << " bits, " << c.image_format << "\n";
  const Json& cam = j["camera"];
  os << "camera      " << cam["file"].get<std::string>() << " (" << c.camera.format << ")\n"
     << pad << cam["model"].get<std::string>() << ", " << c.camera.camera.width << "x" << c.camera.camera.height;
  if (!c.camera.size_known)
    os << " (size from the image)";
  else if (c.camera_stated_width != c.camera.camera.width || c.camera_stated_height != c.camera.camera.height)
    os << " (the file says " << c.camera_stated_width << "x" << c.camera_stated_height << ")";
  os << "\n" << pad << "fx " << num(cam["fx"]) << "  fy " << num(cam["fy"]) << "  cx " << num(cam["cx"]) << "  cy "
     << num(cam["cy"]) << "\n";
  if (!cam["distortion"].empty()) {
    os << pad;
    bool first = true;
    for (const auto& [k, v] : cam["distortion"].items()) {
      os << (first ? "" : "  ") << k << " " << num(v);
      first = false;
    }
    os << "\n";
  }
  if (c.extrinsic_views.empty()) os << "extrinsic   none (no initial extrinsic, ground truth or embedded transform)\n";
  for (const auto& e : j["extrinsics"]) {
    os << "extrinsic   " << e["source"].get<std::string>() << ": " << e["file"].get<std::string>() << " ("
       << e["format"].get<std::string>() << ")\n";
    for (const char* key : {"T_camera_lidar", "T_lidar_camera"}) {
      const Json& t = e[key]["translation_m"];
      const Json& r = e[key]["rpy_deg"];
      os << pad << key << "  t (" << fixed(t["x"], 4) << ", " << fixed(t["y"], 4) << ", " << fixed(t["z"], 4)
         << ") m  rpy (" << fixed(r["roll"], 3) << ", " << fixed(r["pitch"], 3) << ", " << fixed(r["yaw"], 3)
         << ") deg\n";
    }
    os << pad << "rotation " << fixed(e["rotation_angle_deg"], 3) << " deg in all\n";
    if (e.contains("points_in_image"))
      os << pad << thousands(e["points_in_image"].get<std::size_t>()) << " points land in the image\n";
  }
  if (!c.extrinsic_views.empty())
    os << pad << "(rpy: URDF's R = Rz(yaw) Ry(pitch) Rx(roll); a camera looking along the LiDAR's x axis\n"
       << pad << "has T_lidar_camera rpy near (-90, 0, -90))\n";
  if (!c.warnings.empty()) {
    os << "warnings\n";
    for (const auto& w : c.warnings) os << "  - " << w << "\n";
  }
  if (!c.notes.empty()) {
    os << "notes\n";
    for (const auto& n : c.notes) os << "  - " << n << "\n";
  }
  return os.str();
}

}  // namespace mfcalib
