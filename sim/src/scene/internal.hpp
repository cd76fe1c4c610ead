#pragma once
// Internal representation of a loaded scene, shared by the glTF loader (gltf.cpp), the rig
// reader (rig.cpp), the materials (material.cpp) and the Embree front end (scene.cpp).
// Geometry is flattened into world-space triangles: for the small scenes of a calibration
// simulation, one Embree geometry is both the simplest and the fastest layout (no instance level).
#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/sim/scene.hpp"

namespace tinygltf {
struct FsCallbacks;
}

namespace mfcalib::sim::detail {

enum class Wrap { kRepeat, kClamp, kMirror };

/// A decoded base-colour texture: 8-bit sRGB RGBA, top row first (glTF's UV origin is the top left).
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;
  Wrap wrap_s = Wrap::kRepeat;
  Wrap wrap_t = Wrap::kRepeat;
  std::string name;
  float mean_luminance = 0.0f;  ///< mean linear luminance of the texels (meanLuminance), set on load
  /// The texels in linear RGB, four floats each (the fourth 0), for sampleTexture's packed filter;
  /// empty: it converts rgba through the sRGB table (the same values, more instructions).
  std::vector<float> linear;
};

/// At most this many texels of a scene's textures get a linear table (16 bytes a texel: 64 MB).
constexpr std::size_t kMaxLinearTexels = std::size_t{4} << 20;

struct Material {
  std::string name;
  Eigen::Vector4f base_color = Eigen::Vector4f(0.5f, 0.5f, 0.5f, 1.0f);  ///< linear RGBA factor
  int texture = -1;                  ///< index into SceneData::textures, -1 = none
  float lidar_reflectivity = -1.0f;  ///< from extras; < 0 = derive from the base colour
  bool retroreflective = false;
  bool reflectivity_from_texture = true;
};

struct SceneData {
  std::vector<Eigen::Vector3f> positions;  ///< world frame, one per vertex
  std::vector<Eigen::Vector2f> uvs;        ///< TEXCOORD_0, one per vertex (0 when absent)
  std::vector<std::uint32_t> indices;      ///< 3 per triangle
  std::vector<std::uint32_t> tri_material;  ///< per triangle, index into materials
  std::vector<std::uint32_t> tri_object;    ///< per triangle, 1-based object id
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<std::string> object_names;  ///< [0] = "" (no hit)
  Rig rig;
  bool rig_has_lidar = false, rig_has_camera = false;  ///< found so far (nodes, then YAML)
  SceneStats stats;
  Eigen::AlignedBox3f bounds;
};

/// Parses a .gltf/.glb into flattened world-space triangles, materials, textures and the rig found
/// in the node names. Throws mfcalib::Error(file, ...) on anything it cannot use.
SceneData loadGltf(const std::filesystem::path& file);

// Limits on what a scene file may make the loader do (docs/reliability.md): a small file must not
// be able to make it read, allocate or compute without bound.
/// Bytes of the scene file, and of all its external buffers and images together.
constexpr std::size_t kMaxSceneBytes = std::size_t{1} << 30;
/// Nesting of the glTF JSON (a scene needs about 8 levels; extras add a few).
constexpr int kMaxGltfJsonDepth = 64;
/// Coordinates of vertices and sensors, metres from the origin: beyond, float rays lose their
/// precision and Embree's bounds arithmetic overflows (a lidar node at 1e30 tripped an assertion).
constexpr double kMaxCoordinateM = 1e6;
/// "X m from the origin (at most 1e+06 m on each axis)" for a position beyond kMaxCoordinateM.
std::string beyondCoordinateRange(double distance_m);
/// Triangles after node instances are flattened: at least this many...
/// (about 250 bytes each once the BVH is built: 2^20 keep a run under 512 MB)...
constexpr std::size_t kMinTriangleBudget = std::size_t{1} << 20;
/// ...or this many per byte of the scene file (instancing lets a small file name many triangles).
constexpr std::size_t kTrianglesPerFileByte = 1;
/// Texels of all decoded textures together (RGBA, 4 bytes each), at least this many...
constexpr std::size_t kMinTexelBudget = std::size_t{1} << 24;
/// ...or this many per byte of the scene file and its external files.
constexpr std::size_t kTexelsPerFileByte = 64;

/// Surfaces a ray may cross on average (probe rays from the sensors and the scene's centre): a
/// closed room gives 2-10, a street or a forest tens; stacked copies of a mesh give thousands.
constexpr double kMaxMeanSurfacesPerRay = 256.0;
/// Casts the probe rays through the built BVH (whose scene has RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION),
/// fills stats->mean_surfaces_per_ray / max_surfaces_per_ray, and refuses a scene beyond the limit.
void checkRayCost(const std::filesystem::path& file, const SceneData& d, RTCScene scene, SceneStats* stats);

/// The scene's bytes and what tinygltf may read besides them.
struct GltfSource {
  std::filesystem::path file;
  std::filesystem::path folder;  ///< canonical folder of the scene: external files must lie inside
  std::string bytes;
  bool binary = false;
  std::vector<std::string> refusals;  ///< external files refused, for the error message
  std::size_t external_bytes = 0;     ///< read from external files so far
};
/// Reads the file (regular, at most kMaxSceneBytes) and checks a GLB's framing and the JSON's nesting.
void readGltfSource(const std::filesystem::path& file, bool binary, GltfSource* src);
/// File system callbacks for tinygltf confined to src->folder, reading at most kMaxSceneBytes in all.
tinygltf::FsCallbacks confinedFsCallbacks(GltfSource* src);
/// Width and height from a PNG or JPEG header; false for anything else.
bool textureDimensions(const unsigned char* bytes, std::size_t size, int* width, int* height);

/// Reads a rig YAML (keys documented in scene.hpp) over `rig`: each sensor given in the file
/// replaces the one from the glTF nodes. have_lidar / have_camera: in = found in the nodes, out =
/// known after the YAML.
void applyRigYaml(const std::filesystem::path& file, Rig* rig, bool* have_lidar, bool* have_camera);

/// sRGB-encoded 8-bit value to linear [0,1] (IEC 61966-2-1).
float srgbToLinear(std::uint8_t v);
float srgbToLinear(float v);
/// Bilinear texture lookup in linear RGB at glTF UV (texel centres at (i + 0.5) / size).
Eigen::Vector3f sampleTexture(const Texture& texture, const Eigen::Vector2f& uv);
/// Mean Rec. 709 luminance of the texture's texels in linear RGB: the level lidar_reflectivity
/// refers to (a texel's reflectivity is lidar_reflectivity x its luminance / this mean).
float meanLuminance(const Texture& texture);
/// Texture::linear for this texture's rgba.
std::vector<float> linearTexels(const Texture& texture);

}  // namespace mfcalib::sim::detail

namespace mfcalib::sim {

struct Scene::Impl {
  detail::SceneData data;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

}  // namespace mfcalib::sim
