// libFuzzer target: a glTF scene (.glb when the input starts with the GLB magic, else .gltf JSON)
// through tinygltf and the project's own use of what it returns (accessors, buffer views, indices,
// node transforms, materials, textures, the rig), up to the Embree BVH. Then one ray, so that a
// scene that loads is also usable.
#include <cstring>

#include "fuzz_common.hpp"
#include "structure_mutator.hpp"
#include "mfcalib/sim/scene.hpp"

namespace {
// Keys the structure-aware mutator inserts (fuzz/structure_mutator.hpp).
const std::vector<std::string> kGltfKeys = {
    "asset", "version", "scene", "scenes", "nodes", "children", "mesh", "meshes", "primitives",
    "attributes", "POSITION", "TEXCOORD_0", "indices", "material", "materials", "accessors",
    "bufferView", "bufferViews", "buffers", "buffer", "byteOffset", "byteLength", "byteStride", "count",
    "componentType", "type", "uri", "images", "textures", "source", "sampler", "samplers", "extras",
    "lidar_reflectivity", "name", "translation", "rotation", "scale", "matrix", "camera", "cameras",
    "mode", "extensionsRequired", "extensionsUsed", "sparse", "min", "max", "pbrMetallicRoughness",
    "baseColorTexture", "baseColorFactor", "index", "mimeType", "lidar"};
}  // namespace

MFCALIB_FUZZ_STRUCTURE_MUTATOR(mfcalib::fuzz::Kind::kGltf, kGltfKeys)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mfcalib;
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto file = fuzz::writeInput(glb ? "scene.glb" : "scene.gltf", data, size);
  fuzz::expectOnlyMfcalibErrors([&] {
    sim::SceneLoadOptions options;
    options.require_rig = false;
    const sim::Scene scene = sim::Scene::load(file, options);
    sim::Ray ray{Eigen::Vector3f(0.1f, 0.2f, 0.3f), Eigen::Vector3f(0.3f, -0.2f, 1.0f)};
    sim::Hit hit;
    scene.intersect(&ray, &hit, 1);
    if (hit.hit) {
      (void)scene.albedo(hit);
      (void)scene.reflectivity(hit);
    }
  });
  return 0;
}
