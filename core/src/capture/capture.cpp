// Capture folders: the capture.yaml manifest, and loadCapture(), which loads every file and turns
// inconsistencies between them into plain-language warnings.
#include "mfcalib/core/capture.hpp"

#include <algorithm>
#include <sstream>

#include "io/file_format_util.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
using namespace detail;

namespace {

const char* kManifestName = "capture.yaml";
const char* kFormat = "mfcalib-capture/1";
const std::vector<std::string> kKnownKeys = {"format", "lidar_model", "cloud", "image", "camera",
                                             "initial_extrinsic", "ground_truth", "integration_time_s", "beam"};

fs::path path(const fs::path& file, const YAML::Node& root, const std::string& key) {
  const std::string p = text(file, require(file, root, key), key);
  if (p.empty()) throw Error(file, key + " is an empty path");
  return fs::path(p);
}

BeamModel readBeam(const fs::path& file, const YAML::Node& beam) {
  if (!beam.IsMap()) throw Error(file, "beam must be a map (divergence_vertical_deg, divergence_horizontal_deg, ...)");
  BeamModel b;
  b.divergence_vertical_deg = number(file, require(file, beam, "divergence_vertical_deg", "beam"), "beam.divergence_vertical_deg");
  b.divergence_horizontal_deg =
      number(file, require(file, beam, "divergence_horizontal_deg", "beam"), "beam.divergence_horizontal_deg");
  if (beam["orientation_deg"]) b.orientation_deg = number(file, beam["orientation_deg"], "beam.orientation_deg");
  if (beam["divergence_is_fwhm"]) {
    const std::string f = text(file, beam["divergence_is_fwhm"], "beam.divergence_is_fwhm");
    if (f != "true" && f != "false") throw Error(file, "beam.divergence_is_fwhm must be true or false (got '" + f + "')");
    b.divergence_is_fwhm = f == "true";
  }
  if (beam["tail_sigmas"]) b.tail_sigmas = number(file, beam["tail_sigmas"], "beam.tail_sigmas");
  if (!(b.divergence_vertical_deg > 0) || !(b.divergence_horizontal_deg > 0))
    throw Error(file, "beam divergences must be positive (degrees, full angle)");
  if (!(b.tail_sigmas >= 1.0 && b.tail_sigmas <= 6.0))
    throw Error(file, "beam.tail_sigmas must be in [1, 6] (footprint sigmas)");
  return b;
}

// Relative to dir when p lies inside it, so that a folder can be moved; absolute otherwise.
std::string manifestPath(const fs::path& dir, const fs::path& p) {
  if (p.is_relative()) return p.generic_string();
  std::error_code ec;
  const fs::path base = fs::absolute(dir.empty() ? fs::path(".") : dir, ec).lexically_normal();
  const fs::path rel = p.lexically_normal().lexically_relative(base);
  if (!ec && !rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return p.generic_string();
}

std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

}  // namespace

fs::path CaptureManifest::resolve(const fs::path& p) const {
  if (p.is_absolute() || dir.empty()) return p;
  return dir / p;
}

CaptureManifest readCaptureManifest(const fs::path& dir) {
  CaptureManifest m;
  fs::path file;
  std::error_code ec;
  // The error_code forms: a symbolic link loop or a permission problem must become our message
  // (readSmallText names it), not std::filesystem's exception.
  if (fs::is_directory(fs::status(dir, ec))) {
    file = dir / kManifestName;
    m.dir = dir;
    if (!fs::exists(fs::symlink_status(file, ec)))
      throw Error(file, "file does not exist (a capture folder needs a capture.yaml manifest)");
  } else {
    if (!fs::exists(fs::symlink_status(dir, ec))) throw Error(dir, "capture folder does not exist");
    file = dir;  // the manifest itself; anything but a regular file is refused by readSmallText
    m.dir = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  }
  // A key of the wrong kind (a list where a path belongs) makes yaml-cpp throw: name the file.
  withYamlStructureErrors(file, [&] {
    const YAML::Node root = parseYaml(file, normaliseYamlText(readSmallText(file, "a capture manifest")));
    if (root.IsNull()) throw Error(file, "file is empty (expected format, cloud, image, camera, ...)");
    if (!root.IsMap()) throw Error(file, "expected a map of keys (format, cloud, image, camera, ...)");
    if (root["format"]) {
      const std::string f = text(file, root["format"], "format");
      if (f != kFormat) throw Error(file, "format '" + f + "' is not " + kFormat + " (written by a newer version?)");
    }
    for (auto it = root.begin(); it != root.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (std::find(kKnownKeys.begin(), kKnownKeys.end(), key) == kKnownKeys.end()) m.unknown_keys.push_back(key);
    }
    m.cloud = path(file, root, "cloud");
    if (root["image"]) m.image = path(file, root, "image");  // a LiDAR-only simulation has none
    m.camera = path(file, root, "camera");
    if (root["initial_extrinsic"]) m.initial_extrinsic = path(file, root, "initial_extrinsic");
    if (root["ground_truth"]) m.ground_truth = path(file, root, "ground_truth");
    if (root["integration_time_s"]) m.integration_time_s = number(file, root["integration_time_s"], "integration_time_s");
    if (root["lidar_model"]) m.lidar_model = text(file, root["lidar_model"], "lidar_model");
    if (m.lidar_model == "custom") {
      if (!root["beam"]) throw Error(file, "lidar_model is custom but there is no beam: {...} map");
      m.custom_beam = readBeam(file, root["beam"]);
    } else if (root["beam"]) {
      throw Error(file, "beam is only read with lidar_model: custom (the model '" + m.lidar_model + "' has its own)");
    }
  });
  return m;
}

void writeCaptureManifest(const CaptureManifest& m) {
  const fs::path file = (m.dir.empty() ? fs::path(".") : m.dir) / kManifestName;
  if (m.cloud.empty() || m.camera.empty()) throw Error(file, "a capture needs a cloud and a camera file");
  std::ostringstream os;
  os << "# A capture for mfcalib (see docs/file-formats.md). Paths are relative to this folder.\n"
     << "format: " << kFormat << "\n";
  if (!m.lidar_model.empty()) os << "lidar_model: " << quoted(m.lidar_model) << "\n";
  if (m.custom_beam) {
    const BeamModel& b = *m.custom_beam;
    os << "beam: {divergence_vertical_deg: " << formatNumber(b.divergence_vertical_deg)
       << ", divergence_horizontal_deg: " << formatNumber(b.divergence_horizontal_deg)
       << ", orientation_deg: " << formatNumber(b.orientation_deg)
       << ", divergence_is_fwhm: " << (b.divergence_is_fwhm ? "true" : "false")
       << ", tail_sigmas: " << formatNumber(b.tail_sigmas) << "}\n";
  }
  os << "cloud: " << quoted(manifestPath(m.dir, m.cloud)) << "\n"
     << (m.image.empty() ? "" : "image: " + quoted(manifestPath(m.dir, m.image)) + "\n")
     << "camera: " << quoted(manifestPath(m.dir, m.camera)) << "\n";
  if (m.initial_extrinsic) os << "initial_extrinsic: " << quoted(manifestPath(m.dir, *m.initial_extrinsic)) << "\n";
  if (m.ground_truth) os << "ground_truth: " << quoted(manifestPath(m.dir, *m.ground_truth)) << "\n";
  if (m.integration_time_s) os << "integration_time_s: " << formatNumber(*m.integration_time_s) << "\n";
  writeTextAtomic(file, os.str());
}

}  // namespace mfcalib
