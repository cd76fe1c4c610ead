#pragma once
// A simulation scene: triangle meshes from glTF 2.0 (.gltf/.glb), their materials, the sensor rig,
// and an Embree BVH built once. Thread-safe for concurrent ray queries after load().
//
// Scene conventions (docs/scenes.md):
//   - world frame = the glTF frame (y up, metres, right-handed), node transforms applied;
//   - rig: nodes named "lidar" and "camera" (or a rig YAML beside the scene, which wins). The lidar
//     node's frame is the LiDAR frame (x forward, y left, z up); the camera node follows glTF's camera
//     convention (looks down -z, y up) and is converted to the computer-vision camera frame
//     (z forward, y down) on load;
//   - material extras: "lidar_reflectivity" in [0,1], the material's mean reflectivity (else the base
//     colour x texel luminance), "retroreflective": bool, "reflectivity_from_texture": bool (default
//     true: the base colour texture modulates reflectivity around that mean, texel luminance over the
//     texture's mean luminance, so paint makes intensity edges).
//   - primitives without a material get a neutral grey (linear 0.5), not glTF's white;
//   - object ids: one per node that carries a mesh (1-based, in traversal order of the default scene).
//
// Rig YAML (SCENE.rig.yaml beside SCENE.glb, or SceneLoadOptions::rig_yaml). Each sensor given in
// the file replaces the one from the glTF nodes; poses are in the world (glTF) frame, metres:
//   lidar:                       # T_world_lidar, LiDAR frame x forward, y left, z up
//     translation: [x, y, z]
//     rotation_xyzw: [qx, qy, qz, qw]     # unit quaternion (or `matrix:` 16 numbers, row-major 4x4)
//   camera:                      # T_world_camera
//     translation: [x, y, z]
//     rotation_xyzw: [qx, qy, qz, qw]     # (or `matrix:`)
//     frame: cv                  # "cv" (z forward, y down; default) or "gltf" (looks down -z, y up)
//   T_camera_lidar: [16 numbers] # alternative to `camera:`: row-major 4x4, camera = lidar * T^-1
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mfcalib/core/se3.hpp"

namespace mfcalib::sim {

struct SceneLoadOptions {
  std::filesystem::path rig_yaml;  ///< optional rig file; empty = look for SCENE.rig.yaml, then glTF nodes
  bool require_rig = true;         ///< a scene with no rig is an error (the simulator needs one)
  void check() const;
};

struct Rig {
  Isometry3d T_world_lidar = Isometry3d::Identity();
  Isometry3d T_world_camera = Isometry3d::Identity();  ///< computer-vision camera frame (z forward, y down)
  Isometry3d T_camera_lidar() const { return T_world_camera.inverse() * T_world_lidar; }
  bool valid = false;
  double camera_yfov = 0.0;    ///< radians, from a glTF perspective camera on the camera node (0 = none)
  double camera_aspect = 0.0;  ///< width / height from that camera (0 = not given)
  std::string source;          ///< "gltf nodes", the YAML path, or "gltf nodes + YAML"
};

/// One ray query. Origins and directions in the world frame; direction need not be normalised.
struct Ray {
  Eigen::Vector3f origin;
  Eigen::Vector3f direction;
  float tnear = 0.0f;
  float tfar = 1e30f;
};

/// The result of a ray query. distance is along the normalised direction (metres).
struct Hit {
  bool hit = false;
  float distance = 0.0f;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< unit geometric normal, facing the ray
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();      ///< interpolated TEXCOORD_0 (0 when absent)
  std::uint32_t object_id = 0;    ///< 1-based mesh-instance id (0 = no hit)
  std::uint32_t material_id = 0;
  std::uint32_t primitive_id = 0;
};

struct SceneStats {
  std::size_t triangles = 0, instances = 0, materials = 0, textures = 0;
  std::vector<std::string> warnings;  ///< e.g. missing texture, skipped non-triangle primitive
  double load_seconds = 0.0;          ///< parsing and flattening the glTF
  double bvh_seconds = 0.0;           ///< building the Embree BVH
  double mean_surfaces_per_ray = 0.0;  ///< surfaces a probe ray crosses, on average (the ray cost)
  std::uint32_t max_surfaces_per_ray = 0;
};

class Scene {
 public:
  static Scene load(const std::filesystem::path& file, const SceneLoadOptions& options = {});
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  ~Scene();

  /// Closest hits for a batch of rays (coherent packets where possible). Thread-safe.
  void intersect(const Ray* rays, Hit* hits, std::size_t count) const;
  /// True when anything blocks the segment (shadow rays). Thread-safe.
  void occluded(const Ray* rays, bool* blocked, std::size_t count) const;

  /// Linear RGB albedo at a hit (base colour factor x texture, bilinear filtered).
  Eigen::Vector3f albedo(const Hit& hit) const;
  /// True when the hit's material has a base-colour texture (callers may then filter over a footprint).
  bool textured(const Hit& hit) const;
  /// Diffuse LiDAR reflectivity in [0,1] at a hit; *retro set for retroreflective materials.
  float reflectivity(const Hit& hit, bool* retro = nullptr) const;
  /// reflectivity() of `count` hits into rho[k] and retro[k] (the same values; a material without a
  /// reflectivity texture is looked up once per run of hits on it).
  void reflectivities(const Hit* hits, std::size_t count, float* rho, bool* retro) const;

  const Rig& rig() const;
  const SceneStats& stats() const;
  Eigen::AlignedBox3f bounds() const;
  /// Object names by id (index = object_id), for labels and docs.
  const std::vector<std::string>& objectNames() const;
  /// The Embree scene (an RTCScene) for code that issues Embree queries itself: the throughput
  /// probe that measures Embree alone on the simulator's rays (embree_probe.hpp).
  void* embreeScene() const;

 private:
  struct Impl;
  explicit Scene(std::unique_ptr<Impl> impl);
  static Scene loadUnguarded(const std::filesystem::path& file, const SceneLoadOptions& options);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mfcalib::sim
