// Extrinsic readers: canonical YAML/JSON (with a consistency check of its redundant keys),
// OpenCalib JSON, plain 4x4/3x4 matrices, KITTI and OpenCalib calib files.
#include "mfcalib/core/extrinsic_io.hpp"

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>

#include "io/file_format_util.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
using namespace detail;

namespace {

// Hand-edited files carry 6-7 significant digits; anything farther apart than this is a real
// disagreement (a forgotten key after an edit), not rounding.
constexpr double kAgreeRotationRad = 1e-4;
constexpr double kAgreeTranslationM = 1e-4;

Isometry3d rigid(const fs::path& file, const Eigen::Matrix4d& M, const std::string& what) {
  try {
    return isometryFromMatrix(M);
  } catch (const Error& e) {
    throw Error(file, what + ": " + e.what());
  }
}

Eigen::Matrix4d fourByFour(const fs::path& file, const YAML::Node& node, const std::string& what) {
  return matrix(file, node, 4, 4, what);
}

Eigen::Vector3d vec3(const fs::path& file, const YAML::Node& node, const std::string& what) {
  return {number(file, require(file, node, "x", what), what + ".x"),
          number(file, require(file, node, "y", what), what + ".y"),
          number(file, require(file, node, "z", what), what + ".z")};
}

std::string apart(const Isometry3d& a, const Isometry3d& b) {
  std::ostringstream os;
  os.precision(3);
  os << rotationAngleBetween(a.linear(), b.linear()) * 180.0 / M_PI << " deg and "
     << (a.translation() - b.translation()).norm() << " m apart";
  return os.str();
}

std::string threeDigits(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

bool agree(const Isometry3d& a, const Isometry3d& b) {
  return rotationAngleBetween(a.linear(), b.linear()) <= kAgreeRotationRad &&
         (a.translation() - b.translation()).norm() <= kAgreeTranslationM;
}

Extrinsic readCanonical(const fs::path& file, const YAML::Node& root) {
  if (!root.IsMap()) throw Error(file, "not an extrinsic file (expected a map with T_camera_lidar)");
  if (root["format"]) {
    const std::string f = text(file, root["format"], "format");
    if (f != "mfcalib-extrinsic/1")
      throw Error(file, "format '" + f + "' is not mfcalib-extrinsic/1 (written by a newer version?)");
  }
  Extrinsic e;
  e.format = "mfcalib";
  if (const YAML::Node frames = root["frames"]) {
    if (frames["parent"]) e.camera_frame = text(file, frames["parent"], "frames.parent");
    if (frames["child"]) e.lidar_frame = text(file, frames["child"], "frames.child");
  }
  // Every key that states the transform gives one candidate for T_camera_lidar.
  std::vector<std::pair<std::string, Isometry3d>> candidates;
  if (root["T_camera_lidar"])
    candidates.emplace_back("T_camera_lidar", rigid(file, fourByFour(file, root["T_camera_lidar"], "T_camera_lidar"),
                                                    "T_camera_lidar"));
  if (root["T_lidar_camera"])
    candidates.emplace_back("T_lidar_camera", rigid(file, fourByFour(file, root["T_lidar_camera"], "T_lidar_camera"),
                                                    "T_lidar_camera")
                                                  .inverse());
  // translation and quaternion each state one half of the transform; they are checked on that half.
  std::optional<Eigen::Vector3d> t;
  std::optional<Eigen::Matrix3d> R;
  if (root["translation"]) t = vec3(file, root["translation"], "translation");
  if (root["quaternion"]) {
    const YAML::Node q = root["quaternion"];
    const Eigen::Quaterniond quat(number(file, require(file, q, "w", "quaternion"), "quaternion.w"),
                                  number(file, require(file, q, "x", "quaternion"), "quaternion.x"),
                                  number(file, require(file, q, "y", "quaternion"), "quaternion.y"),
                                  number(file, require(file, q, "z", "quaternion"), "quaternion.z"));
    if (std::fabs(quat.norm() - 1.0) > 1e-3)
      throw Error(file, "quaternion is not of unit length (|q| = " + formatNumber(quat.norm()) + ")");
    R = quat.normalized().toRotationMatrix();
  }
  if (candidates.empty()) {
    if (!t && !R) throw Error(file, "missing key 'T_camera_lidar' (or T_lidar_camera, or translation + quaternion)");
    if (!R) throw Error(file, "translation without quaternion (the rotation is missing)");
    if (!t) throw Error(file, "quaternion without translation (the translation is missing)");
    Isometry3d T = Isometry3d::Identity();
    T.linear() = *R;
    T.translation() = *t;
    e.T_camera_lidar = T;
    return e;
  }

  const Isometry3d& primary = candidates[0].second;
  const std::string& primary_name = candidates[0].first;
  std::string disagreements;
  auto disagree = [&](const std::string& key, const std::string& how) {
    disagreements += (disagreements.empty() ? "" : "; ") + key + " disagrees with " + primary_name + " (" + how + ")";
  };
  for (std::size_t i = 1; i < candidates.size(); ++i)
    if (!agree(primary, candidates[i].second)) disagree(candidates[i].first, apart(primary, candidates[i].second));
  if (R) {
    const double angle = rotationAngleBetween(primary.linear(), *R);
    if (angle > kAgreeRotationRad) disagree("quaternion", threeDigits(angle * 180.0 / M_PI) + " deg apart");
  }
  if (t) {
    const double d = (primary.translation() - *t).norm();
    if (d > kAgreeTranslationM) disagree("translation", threeDigits(d) + " m apart");
  }
  if (!disagreements.empty()) throw Error(file, disagreements);
  e.T_camera_lidar = candidates[0].second;
  return e;
}

Extrinsic readOpenCalibJson(const fs::path& file, const YAML::Node& root) {
  const std::string name = root.begin()->first.as<std::string>();
  const YAML::Node body = root.begin()->second;
  const std::string where = name + ".param";
  const YAML::Node calib = require(file, require(file, body, "param", name), "sensor_calib", where);
  const Eigen::MatrixXd M = sizedMatrix(file, calib, -1, 4, where + ".sensor_calib");
  if (M.rows() != 3 && M.rows() != 4)
    throw Error(file, where + ".sensor_calib must be 4x4 or 3x4, got " + std::to_string(M.rows()) + "x4");
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRows(M.rows()) = M;
  Extrinsic e;
  e.format = "opencalib-json";
  // "<lidar>-to-<camera>-extrinsic": sensor_calib maps the LiDAR (sensor_name) into the camera
  // (target_sensor_name).
  e.T_camera_lidar = rigid(file, T, where + ".sensor_calib");
  if (body["target_sensor_name"]) e.camera_frame = text(file, body["target_sensor_name"], name + ".target_sensor_name");
  if (body["sensor_name"]) e.lidar_frame = text(file, body["sensor_name"], name + ".sensor_name");
  return e;
}

Extrinsic readPlainMatrix(const fs::path& file, const std::vector<LabelledLine>& lines) {
  std::vector<std::vector<double>> rows;
  for (const auto& l : lines) rows.push_back(parseNumberList(file, l.rest, "line " + std::to_string(l.line_number)));
  std::vector<double> flat;
  if (rows.size() == 1) {
    flat = rows[0];
    if (flat.size() != 12 && flat.size() != 16)
      throw Error(file, "expected a 4x4 or 3x4 matrix, got one line of " + std::to_string(flat.size()) + " numbers");
  } else {
    if (rows.size() != 3 && rows.size() != 4)
      throw Error(file, "expected a 4x4 or 3x4 matrix, got " + std::to_string(rows.size()) + " rows");
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (rows[r].size() != 4)
        throw Error(file, "expected a 4x4 or 3x4 matrix, but row " + std::to_string(r + 1) + " has " +
                              std::to_string(rows[r].size()) + " numbers");
      flat.insert(flat.end(), rows[r].begin(), rows[r].end());
    }
  }
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  for (std::size_t i = 0; i < flat.size(); ++i) M(static_cast<int>(i / 4), static_cast<int>(i % 4)) = flat[i];
  Extrinsic e;
  e.format = "matrix";
  e.T_camera_lidar = rigid(file, M, "matrix");
  return e;
}

bool hasLabel(const std::vector<LabelledLine>& lines, const std::string& label) {
  for (const auto& l : lines)
    if (l.label == label) return true;
  return false;
}

// A KITTI line on its own (what toKittiLine() writes), possibly with R0_rect but without P2.
Extrinsic readKittiLines(const fs::path& file, const std::vector<LabelledLine>& lines) {
  Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
  for (const auto& l : lines) {
    const std::string what = "line " + std::to_string(l.line_number) + ": " + l.label;
    if (l.label == "R0_rect") {
      const auto v = parseNumberList(file, l.rest, what);
      if (v.size() != 9) throw Error(file, what + " must hold 9 numbers (3x3), got " + std::to_string(v.size()));
      for (int i = 0; i < 9; ++i) R0(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
    } else if (l.label == "Tr_velo_to_cam" || l.label == "Tr") {
      const auto v = parseNumberList(file, l.rest, what);
      if (v.size() != 12) throw Error(file, what + " must hold 12 numbers (3x4), got " + std::to_string(v.size()));
      for (int i = 0; i < 12; ++i) Tr(i / 4, i % 4) = v[static_cast<std::size_t>(i)];
    }
  }
  Extrinsic e;
  e.format = "kitti";
  e.T_camera_lidar = rigid(file, R0, "R0_rect") * rigid(file, Tr, "Tr_velo_to_cam");
  return e;
}

bool allUnlabelledNumbers(const fs::path& file, const std::vector<LabelledLine>& lines) {
  if (lines.empty()) return false;
  for (const auto& l : lines) {
    if (!l.label.empty()) return false;
    // Words that spell a non-finite number count as numbers here, so that a matrix holding "nan"
    // is reported by parseNumberList as not finite instead of as "not an extrinsic file".
    std::string r = l.rest;
    for (char& ch : r) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    for (const char* word : {"infinity", "nan", "inf"})
      for (std::size_t at = r.find(word); at != std::string::npos; at = r.find(word)) r.replace(at, std::strlen(word), "0");
    // Reject YAML list items ("- [1, 2]") and anything with letters other than exponents.
    for (char ch : r)
      if (!(std::isdigit(static_cast<unsigned char>(ch)) || std::isspace(static_cast<unsigned char>(ch)) ||
            ch == '.' || ch == ',' || ch == '-' || ch == '+' || ch == 'e' || ch == '[' || ch == ']' || ch == ';'))
        return false;
    if (r.rfind("- ", 0) == 0) return false;
  }
  return true;
}

Extrinsic readExtrinsicByContent(const fs::path& file) {
  const std::string raw = readSmallText(file, "an extrinsic file");
  const char first = firstNonBlank(raw);
  if (first == '\0') throw Error(file, "file is empty (expected an extrinsic)");
  if (first == '{') {
    const YAML::Node root = jsonToYaml(parseJson(file, raw));
    if (root.IsMap() && root.size() == 1 && root.begin()->second.IsMap() && root.begin()->second["param"]) {
      if (root.begin()->second["param"]["cam_K"])
        throw Error(file, "OpenCalib camera intrinsics (param.cam_K), not an extrinsic file");
      return readOpenCalibJson(file, root);
    }
    return readCanonical(file, root);
  }
  const std::vector<LabelledLine> lines = labelledLines(raw);
  if (allUnlabelledNumbers(file, lines)) return readPlainMatrix(file, lines);
  if (hasLabel(lines, "P2") || hasLabel(lines, "K")) {
    // A whole KITTI or OpenCalib calib file: the camera reader knows it (and P2's baseline).
    CameraFile cf = readCameraFile(file);
    if (!cf.T_camera_lidar) throw Error(file, "calibration file without a LiDAR-to-camera transform (no Tr_velo_to_cam / T:)");
    Extrinsic e;
    e.format = cf.format;
    e.T_camera_lidar = *cf.T_camera_lidar;
    return e;
  }
  if (hasLabel(lines, "Tr_velo_to_cam") || hasLabel(lines, "Tr")) return readKittiLines(file, lines);
  return readCanonical(file, parseYaml(file, normaliseYamlText(raw)));
}

}  // namespace

Extrinsic readExtrinsicFile(const fs::path& file) {
  return withYamlStructureErrors(file, [&] { return readExtrinsicByContent(file); });
}

}  // namespace mfcalib
