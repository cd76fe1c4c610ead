// readCameraFile(): recognise the intrinsics format by content, dispatch, check. Plus the shared
// pieces every reader uses (camera matrix, distortion by count or by name) and the canonical
// camera.yaml reader and writer.
#include "mfcalib/core/camera_io.hpp"

#include <cmath>
#include <sstream>

#include "camera/readers.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
using namespace detail;

namespace detail {

void setPinhole(const fs::path& file, const Eigen::MatrixXd& K, const std::string& what, CameraModel* camera) {
  if (K.rows() != 3 || K.cols() != 3)
    throw Error(file, what + " must be 3x3, got " + std::to_string(K.rows()) + "x" + std::to_string(K.cols()));
  if (std::fabs(K(2, 0)) > 1e-12 || std::fabs(K(2, 1)) > 1e-12 || std::fabs(K(2, 2) - 1.0) > 1e-9 ||
      std::fabs(K(1, 0)) > 1e-12) {
    std::ostringstream os;
    os << what << " is not a camera matrix [fx s cx; 0 fy cy; 0 0 1] (rows 2-3 are " << K(1, 0) << " "
       << K(1, 1) << " " << K(1, 2) << " / " << K(2, 0) << " " << K(2, 1) << " " << K(2, 2) << ")";
    throw Error(file, os.str());
  }
  // The camera models have no skew term; a tiny one (rounding) is harmless, a real one is not.
  if (std::fabs(K(0, 1)) > 1e-6 * std::fabs(K(0, 0)))
    throw Error(file, what + " has skew " + formatNumber(K(0, 1)) + ", which the camera models do not support");
  camera->fx = K(0, 0);
  camera->fy = K(1, 1);
  camera->cx = K(0, 2);
  camera->cy = K(1, 2);
}

void setDistortionByCount(const fs::path& file, std::vector<double> coeffs, const std::string& what,
                          CameraModel* camera) {
  switch (coeffs.size()) {
    case 0: camera->model = DistortionModel::kNone; break;
    case 4: coeffs.push_back(0.0); [[fallthrough]];  // k1 k2 p1 p2 -> plumb_bob with k3 = 0
    case 5: camera->model = DistortionModel::kPlumbBob; break;
    case 8: camera->model = DistortionModel::kRationalPolynomial; break;
    default:
      throw Error(file, what + " has " + std::to_string(coeffs.size()) +
                            " coefficients; expected 4 or 5 (plumb_bob), 8 (rational_polynomial) or 0 (12- and "
                            "14-term OpenCV models are not supported)");
  }
  camera->distortion = std::move(coeffs);
}

void setDistortionByName(const fs::path& file, const std::string& name, std::vector<double> coeffs,
                         CameraModel* camera) {
  if (name.empty()) {  // some ROS drivers publish distortion_model "" with all-zero coefficients
    bool zero = true;
    for (double c : coeffs) zero = zero && c == 0.0;
    if (zero) coeffs.clear();
    setDistortionByCount(file, std::move(coeffs), "distortion coefficients", camera);
    return;
  }
  DistortionModel m;
  try {
    m = parseDistortionModel(name);
  } catch (const Error& e) {
    throw Error(file, e.what());
  }
  const std::size_t n = coeffs.size();
  if (m == DistortionModel::kPlumbBob && n == 4) coeffs.push_back(0.0);
  if (m == DistortionModel::kNone) {
    for (double c : coeffs)
      if (c != 0.0) throw Error(file, "distortion model '" + name + "' but the coefficients are not all zero");
    coeffs.clear();
  }
  if (static_cast<int>(coeffs.size()) != distortionSize(m))
    throw Error(file, "distortion model '" + name + "' takes " +
                          (m == DistortionModel::kPlumbBob ? std::string("4 or 5")
                                                           : std::to_string(distortionSize(m))) +
                          " coefficients, got " + std::to_string(n));
  camera->model = m;
  camera->distortion = std::move(coeffs);
}

std::vector<std::string> distortionNames(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return {};
    case DistortionModel::kPlumbBob: return {"k1", "k2", "p1", "p2", "k3"};
    case DistortionModel::kRationalPolynomial: return {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
    case DistortionModel::kEquidistant: return {"k1", "k2", "k3", "k4"};
  }
  return {};
}

CameraFile readCanonicalCamera(const fs::path& file, const YAML::Node& root) {
  if (root["format"]) {
    const std::string f = text(file, root["format"], "format");
    if (f != "mfcalib-camera/1")
      throw Error(file, "format '" + f + "' is not mfcalib-camera/1 (written by a newer version?)");
  }
  CameraFile cf;
  cf.format = "mfcalib";
  CameraModel& c = cf.camera;
  c.width = integer(file, require(file, root, "width"), "width");
  c.height = integer(file, require(file, root, "height"), "height");
  c.fx = number(file, require(file, root, "fx"), "fx");
  c.fy = number(file, require(file, root, "fy"), "fy");
  c.cx = number(file, require(file, root, "cx"), "cx");
  c.cy = number(file, require(file, root, "cy"), "cy");
  const std::string model = text(file, require(file, root, "model"), "model");
  try {
    c.model = parseDistortionModel(model);
  } catch (const Error& e) {
    throw Error(file, e.what());
  }
  const std::vector<std::string> names = distortionNames(c.model);
  const YAML::Node d = root["distortion"];
  if (!names.empty() && !d) throw Error(file, "missing key 'distortion' (model " + model + ")");
  if (d && !d.IsNull()) {
    if (!d.IsMap()) throw Error(file, "distortion must be a map of named coefficients (k1: ..., k2: ...)");
    for (auto it = d.begin(); it != d.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      bool known = false;
      for (const auto& n : names) known = known || n == key;
      if (!known) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : " ") + n;
        throw Error(file, "distortion." + key + " is not a coefficient of " + model +
                              (list.empty() ? " (it takes none)" : " (it takes " + list + ")"));
      }
    }
  }
  for (const auto& n : names) c.distortion.push_back(number(file, require(file, d, n, "distortion"), "distortion." + n));
  return cf;
}

namespace {

// A table of "LABEL: numbers" lines (KITTI, OpenCalib calib.txt), as opposed to YAML.
bool isNumberTable(const fs::path& file, const std::vector<LabelledLine>& lines) {
  if (lines.empty()) return false;
  for (const auto& l : lines) {
    // KITTI and OpenCalib rows hold several blank-separated numbers and never brackets or commas;
    // that keeps YAML such as "size: [640, 480]" or "fx: 300" out.
    if (l.label.empty() || l.rest.find_first_of("[],{}") != std::string::npos) return false;
    try {
      if (parseNumberList(file, l.rest, l.label).size() < 2) return false;
    } catch (const Error&) {
      return false;
    }
  }
  return true;
}

bool hasLabel(const std::vector<LabelledLine>& lines, const std::string& label) {
  for (const auto& l : lines)
    if (l.label == label) return true;
  return false;
}

const char* kKnownFormats =
    "ROS camera_info, OpenCV FileStorage, Kalibr camchain, KITTI calib.txt, OpenCalib JSON or calib.txt, "
    "mfcalib camera.yaml";

CameraFile readByContent(const fs::path& file) {
  const std::string raw = readSmallText(file, "camera intrinsics");
  const char first = firstNonBlank(raw);
  if (first == '\0') throw Error(file, "file is empty (expected camera intrinsics)");

  if (first == '{' || first == '[') {
    const YAML::Node root = jsonToYaml(parseJson(file, raw));
    if (root.IsMap() && root.size() == 1 && root.begin()->second.IsMap() && root.begin()->second["param"]) {
      if (root.begin()->second["param"]["sensor_calib"])
        throw Error(file, "an OpenCalib extrinsic file (param.sensor_calib), not camera intrinsics");
      return readOpenCalibJsonCamera(file, root);
    }
    if (root.IsMap() && (root["fx"] || root["format"])) return readCanonicalCamera(file, root);
    throw Error(file, std::string("JSON that is not camera intrinsics this tool reads (expected ") + kKnownFormats + ")");
  }

  const std::vector<LabelledLine> lines = labelledLines(raw);
  if (isNumberTable(file, lines)) {
    if (hasLabel(lines, "P2")) return readKittiCamera(file, lines);
    if (hasLabel(lines, "K")) return readOpenCalibTxtCamera(file, lines);
    throw Error(file, "a table of numbers without P2: (KITTI) or K: (OpenCalib): not camera intrinsics");
  }

  bool opencv_header = false;
  const std::string yaml_text = normaliseYamlText(raw, &opencv_header);
  const YAML::Node root = parseYaml(file, yaml_text);
  if (!root.IsMap()) throw Error(file, std::string("not camera intrinsics this tool reads (expected ") + kKnownFormats + ")");
  if (opencv_header || raw.find("!!opencv-matrix") != std::string::npos) return readOpenCvCamera(file, root);
  if (root["cam0"]) return readKalibrCamera(file, root);
  if (root["camera_matrix"] || root["image_width"]) return readRosCamera(file, root);
  if (root["fx"] || root["format"] || root["model"]) return readCanonicalCamera(file, root);
  if (root["T_camera_lidar"] || root["T_lidar_camera"])
    throw Error(file, "an extrinsic file (T_camera_lidar), not camera intrinsics");
  throw Error(file, std::string("YAML that is not camera intrinsics this tool reads (expected ") + kKnownFormats + ")");
}

}  // namespace
}  // namespace detail

CameraFile readCameraFile(const fs::path& file) {
  CameraFile cf = detail::withYamlStructureErrors(file, [&] { return detail::readByContent(file); });
  if (cf.size_known) {
    try {
      cf.camera.check();
    } catch (const Error& e) {
      throw Error(file, e.what());
    }
  } else {
    // The size comes later (from the image); check the rest now with a placeholder size so that a
    // bad focal length or coefficient count is reported against this file.
    CameraModel probe = cf.camera;
    probe.width = probe.height = 1;
    try {
      probe.check();
    } catch (const Error& e) {
      throw Error(file, e.what());
    }
  }
  return cf;
}

void writeCameraYaml(const fs::path& file, const CameraModel& camera) {
  CameraModel c = camera;
  c.check();  // never write a file the reader would reject
  std::ostringstream os;
  os << "# Camera intrinsics (mfcalib canonical format, see docs/file-formats.md).\n"
     << "# Pixel (0,0) is the centre of the top-left pixel; distortion in OpenCV's convention.\n"
     << "format: mfcalib-camera/1\n"
     << "model: " << distortionModelName(c.model) << "\n"
     << "width: " << c.width << "\n"
     << "height: " << c.height << "\n"
     << "fx: " << formatNumber(c.fx) << "\n"
     << "fy: " << formatNumber(c.fy) << "\n"
     << "cx: " << formatNumber(c.cx) << "\n"
     << "cy: " << formatNumber(c.cy) << "\n";
  const auto names = distortionNames(c.model);
  if (names.empty()) {
    os << "distortion: {}\n";
  } else {
    os << "distortion:\n";
    for (std::size_t i = 0; i < names.size(); ++i) os << "  " << names[i] << ": " << formatNumber(c.distortion[i]) << "\n";
  }
  writeTextAtomic(file, os.str());
}

}  // namespace mfcalib
