// The rig YAML beside a scene (keys documented in scene.hpp). It exists so that a scene made in a
// DCC tool need not carry sensor nodes, and so that one scene can be simulated with several rigs.
#include <yaml-cpp/yaml.h>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "scene/internal.hpp"

namespace mfcalib::sim::detail {
namespace {

namespace fs = std::filesystem;

std::vector<double> numbers(const YAML::Node& node, size_t n, const fs::path& file, const std::string& key) {
  if (!node.IsSequence() || node.size() != n) {
    throw Error(file, key + " must be a list of " + std::to_string(n) + " numbers");
  }
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) {
    try {
      v[i] = node[i].as<double>();
    } catch (const YAML::Exception&) {
      throw Error(file, key + "[" + std::to_string(i) + "] is not a number");
    }
    if (!std::isfinite(v[i])) throw Error(file, key + "[" + std::to_string(i) + "] is not finite");
  }
  return v;
}

Isometry3d matrix16(const YAML::Node& node, const fs::path& file, const std::string& key) {
  const std::vector<double> v = numbers(node, 16, file, key);
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<size_t>(r * 4 + c)];
  try {
    return isometryFromMatrix(M);
  } catch (const Error& e) {
    throw Error(file, key + ": " + e.what());
  }
}

Isometry3d pose(const YAML::Node& node, const fs::path& file, const std::string& key) {
  if (!node.IsMap()) throw Error(file, key + " must be a map (translation, rotation_xyzw or matrix)");
  if (node["matrix"]) return matrix16(node["matrix"], file, key + ".matrix");
  Isometry3d T = Isometry3d::Identity();
  if (node["translation"]) {
    const auto t = numbers(node["translation"], 3, file, key + ".translation");
    T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  }
  if (node["rotation_xyzw"]) {
    const auto q = numbers(node["rotation_xyzw"], 4, file, key + ".rotation_xyzw");
    Eigen::Quaterniond Q(q[3], q[0], q[1], q[2]);
    if (std::abs(Q.norm() - 1.0) > 1e-3) throw Error(file, key + ".rotation_xyzw is not a unit quaternion");
    T.linear() = Q.normalized().toRotationMatrix();
  }
  return T;
}

}  // namespace

static void applyRigYamlUnguarded(const fs::path& file, Rig* rig, bool* have_lidar_io, bool* have_camera_io) {
  // Bounded like every other input text: a regular file of at most 4 MB, nesting and alias
  // expansion limited (core/text_limits.hpp).
  const YAML::Node root = loadYamlBounded(readBoundedText(file, "a rig YAML"), file);
  if (!root.IsMap()) throw Error(file, "rig YAML must be a map with lidar / camera / T_camera_lidar");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "lidar" && key != "camera" && key != "T_camera_lidar") {
      throw Error(file, "unknown rig key '" + key + "' (expected lidar, camera, T_camera_lidar)");
    }
  }
  bool changed = false;
  bool& have_lidar = *have_lidar_io;
  bool& have_camera = *have_camera_io;
  const bool from_nodes = have_lidar || have_camera;
  if (root["lidar"]) {
    rig->T_world_lidar = pose(root["lidar"], file, "lidar");
    have_lidar = changed = true;
  }
  if (root["camera"] && root["T_camera_lidar"]) {
    throw Error(file, "give either camera or T_camera_lidar, not both");
  }
  if (root["camera"]) {
    Isometry3d T = pose(root["camera"], file, "camera");
    const std::string frame = root["camera"]["frame"] ? root["camera"]["frame"].as<std::string>() : "cv";
    if (frame == "gltf") {
      Isometry3d T_gltf_cv = Isometry3d::Identity();
      T_gltf_cv.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
      T = T * T_gltf_cv;
    } else if (frame != "cv") {
      throw Error(file, "camera.frame must be 'cv' or 'gltf', not '" + frame + "'");
    }
    rig->T_world_camera = T;
    have_camera = changed = true;
  }
  if (root["T_camera_lidar"]) {
    if (!have_lidar) throw Error(file, "T_camera_lidar needs the lidar pose (a lidar: entry or a 'lidar' node)");
    rig->T_world_camera = rig->T_world_lidar * matrix16(root["T_camera_lidar"], file, "T_camera_lidar").inverse();
    have_camera = changed = true;
  }
  if (!changed) throw Error(file, "rig YAML gives no sensor pose");
  // Beyond this, rays lose their precision and Embree's bounds overflow (scene/internal.hpp).
  for (const auto& [name, T] : {std::pair<const char*, const Isometry3d*>{"lidar", &rig->T_world_lidar},
                                {"camera", &rig->T_world_camera}})
    if (T->translation().cwiseAbs().maxCoeff() > kMaxCoordinateM)
      throw Error(file, std::string(name) + " is " + beyondCoordinateRange(T->translation().norm()));
  rig->source = from_nodes ? "gltf nodes + " + file.string() : file.string();
  rig->valid = have_lidar && have_camera;
}

void applyRigYaml(const fs::path& file, Rig* rig, bool* have_lidar_io, bool* have_camera_io) {
  // A node of the wrong kind (a key under a list, a map where text belongs) makes yaml-cpp throw
  // from deep inside: report it against the file, like every other problem.
  try {
    applyRigYamlUnguarded(file, rig, have_lidar_io, have_camera_io);
  } catch (const YAML::Exception& e) {
    throw Error(file, "unexpected rig YAML structure at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace mfcalib::sim::detail
