// glTF 2.0 binary writer for generated scenes (tinygltf's serializer; Debian's shared libtinygltf
// holds the implementation, so TINYGLTF_IMPLEMENTATION is not defined here).
//
// Layout: one buffer; vertex attributes of all meshes share three buffer views (positions, normals,
// UVs) and one for indices; every texture is a PNG in its own buffer view (mimeType image/png), so
// the .glb is self-contained. One node per mesh (object ids follow), and the rig as a parent node
// "rig" (the LiDAR's pose) with children "lidar" (identity) and "camera" (a glTF perspective camera:
// looks down -z, y up). PNGs are encoded in memory with OpenImageIO (core's encodePng) at a fixed
// compression level, and nothing time- or host-dependent is written, so equal options give equal
// bytes.
#include <tiny_gltf.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"
#include "scene_generator/internal.hpp"

namespace mfcalib::sim {
namespace {

std::vector<unsigned char> encodePng(const GenTexture& t) {
  try {
    return mfcalib::encodePng(t.name + ".png", t.image, 9);
  } catch (const Error& e) {
    throw Error("scene generator: cannot encode texture '" + t.name + "' as PNG (" + e.what() + ")");
  }
}

class GlbWriter {
 public:
  explicit GlbWriter(const GeneratedScene& s) : s_(s) { model_.buffers.emplace_back(); }

  std::vector<std::uint8_t> run() {
    model_.asset.version = "2.0";
    model_.asset.generator = "mfcalib scene";
    tinygltf::Value::Object info;
    info["kind"] = tinygltf::Value(s_.options.kind);
    info["seed"] = tinygltf::Value(static_cast<int>(s_.options.seed));
    info["size"] = tinygltf::Value(s_.options.size);
    info["texture_size"] = tinygltf::Value(s_.options.texture_size);
    if (s_.options.vary) info["vary"] = tinygltf::Value(true);
    model_.asset.extras = tinygltf::Value(info);
    samplers();
    textures();
    materials();
    meshes();
    rig();
    tinygltf::Scene scene;
    scene.name = s_.options.kind;
    for (int i = 0; i < static_cast<int>(model_.nodes.size()); ++i)
      if (!isChild(i)) scene.nodes.push_back(i);
    model_.scenes.push_back(scene);
    model_.defaultScene = 0;
    std::ostringstream os;
    tinygltf::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToStream(&model_, os, false, true))
      throw Error("scene generator: tinygltf could not serialise the scene");
    const std::string bytes = os.str();
    return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
  }

 private:
  int view(const void* data, size_t bytes, int target) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  void samplers() {
    tinygltf::Sampler repeat, clamp;
    for (tinygltf::Sampler* s : {&repeat, &clamp}) {
      s->magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
      s->minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    }
    repeat.wrapS = repeat.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
    clamp.wrapS = clamp.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model_.samplers = {repeat, clamp};
  }

  void textures() {
    for (const GenTexture& t : s_.textures) {
      const std::vector<unsigned char> png = encodePng(t);
      tinygltf::Image img;
      img.name = t.name;
      img.mimeType = "image/png";
      img.bufferView = view(png.data(), png.size(), 0);
      model_.images.push_back(img);
      tinygltf::Texture tex;
      tex.name = t.name;
      tex.source = static_cast<int>(model_.images.size()) - 1;
      tex.sampler = t.repeat ? 0 : 1;
      model_.textures.push_back(tex);
    }
  }

  void materials() {
    for (const GenMaterial& m : s_.materials) {
      tinygltf::Material g;
      g.name = m.name;
      g.pbrMetallicRoughness.baseColorFactor = {m.base_color.x(), m.base_color.y(), m.base_color.z(), 1.0};
      g.pbrMetallicRoughness.baseColorTexture.index = m.texture;
      g.pbrMetallicRoughness.metallicFactor = 0.0;
      g.pbrMetallicRoughness.roughnessFactor = 0.9;
      g.doubleSided = true;
      tinygltf::Value::Object extras;
      // Rounded so the JSON stays short and stable; absent: the texture's own luminance (scene.hpp).
      if (m.lidar_reflectivity >= 0.0)
        extras["lidar_reflectivity"] = tinygltf::Value(std::round(m.lidar_reflectivity * 1e4) / 1e4);
      extras["retroreflective"] = tinygltf::Value(m.retroreflective);
      extras["reflectivity_from_texture"] = tinygltf::Value(m.reflectivity_from_texture);
      g.extras = tinygltf::Value(extras);
      model_.materials.push_back(g);
    }
  }

  int accessor(int view_index, size_t offset, size_t count, int component, int type) {
    tinygltf::Accessor a;
    a.bufferView = view_index;
    a.byteOffset = offset;
    a.count = count;
    a.componentType = component;
    a.type = type;
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  void meshes() {
    std::vector<float> pos, nrm, uv;
    std::vector<std::uint32_t> idx;
    for (const GenMesh& m : s_.meshes) {
      for (size_t i = 0; i < m.positions.size(); ++i) {
        for (int k = 0; k < 3; ++k) pos.push_back(m.positions[i][k]);
        for (int k = 0; k < 3; ++k) nrm.push_back(m.normals[i][k]);
        for (int k = 0; k < 2; ++k) uv.push_back(m.uvs[i][k]);
      }
      idx.insert(idx.end(), m.indices.begin(), m.indices.end());
    }
    const int vp = view(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    const int vn = view(nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    const int vu = view(uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    const int vi = view(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    size_t v0 = 0, i0 = 0;
    for (const GenMesh& m : s_.meshes) {
      tinygltf::Primitive prim;
      const int ap = accessor(vp, v0 * 12, m.positions.size(), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
      Eigen::Vector3f lo = m.positions.front(), hi = m.positions.front();
      for (const auto& p : m.positions) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      model_.accessors[static_cast<size_t>(ap)].minValues = {lo.x(), lo.y(), lo.z()};
      model_.accessors[static_cast<size_t>(ap)].maxValues = {hi.x(), hi.y(), hi.z()};
      prim.attributes["POSITION"] = ap;
      prim.attributes["NORMAL"] = accessor(vn, v0 * 12, m.normals.size(), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
      prim.attributes["TEXCOORD_0"] = accessor(vu, v0 * 8, m.uvs.size(), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
      // Indices are local to the mesh: the shared view holds them per mesh, offsets in bytes.
      prim.indices = accessor(vi, i0 * 4, m.indices.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR);
      prim.material = m.material;
      prim.mode = TINYGLTF_MODE_TRIANGLES;
      tinygltf::Mesh gm;
      gm.name = m.name;
      gm.primitives.push_back(prim);
      model_.meshes.push_back(gm);
      tinygltf::Node node;
      node.name = m.name;
      node.mesh = static_cast<int>(model_.meshes.size()) - 1;
      model_.nodes.push_back(node);
      v0 += m.positions.size();
      i0 += m.indices.size();
    }
  }

  static void setPose(tinygltf::Node* n, const Isometry3d& T) {
    const Eigen::Quaterniond q(T.linear());
    n->translation = {T.translation().x(), T.translation().y(), T.translation().z()};
    n->rotation = {q.x(), q.y(), q.z(), q.w()};
  }

  void rig() {
    tinygltf::Camera cam;
    cam.name = "camera";
    cam.type = "perspective";
    cam.perspective.aspectRatio = static_cast<double>(s_.image_width) / s_.image_height;
    cam.perspective.yfov = 2.0 * std::atan(0.5 * s_.image_height / s_.camera_fx);
    cam.perspective.znear = 0.05;
    cam.perspective.zfar = 500.0;
    model_.cameras.push_back(cam);

    tinygltf::Node rig, lidar, camera;
    rig.name = "rig";
    setPose(&rig, s_.T_world_lidar);
    lidar.name = "lidar";
    camera.name = "camera";
    camera.camera = 0;
    // glTF camera axes = computer-vision axes with y and z flipped (diag(1,-1,-1) is its own inverse).
    Isometry3d T_cv_gltf = Isometry3d::Identity();
    T_cv_gltf.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    setPose(&camera, s_.T_world_lidar.inverse() * s_.T_world_camera * T_cv_gltf);
    tinygltf::Value::Object cam_extras;
    cam_extras["image_width"] = tinygltf::Value(s_.image_width);
    cam_extras["image_height"] = tinygltf::Value(s_.image_height);
    cam_extras["fx"] = tinygltf::Value(s_.camera_fx);
    camera.extras = tinygltf::Value(cam_extras);
    const int base = static_cast<int>(model_.nodes.size());
    rig.children = {base + 1, base + 2};
    model_.nodes.push_back(rig);
    model_.nodes.push_back(lidar);
    model_.nodes.push_back(camera);
  }

  bool isChild(int i) const {
    for (const auto& n : model_.nodes)
      for (int c : n.children)
        if (c == i) return true;
    return false;
  }

  const GeneratedScene& s_;
  tinygltf::Model model_;
};

}  // namespace

std::vector<std::uint8_t> encodeGlb(const GeneratedScene& scene) {
  if (scene.meshes.empty()) throw Error("scene generator: the scene has no meshes");
  return GlbWriter(scene).run();
}

SceneWriteResult writeSceneGlb(const GeneratedScene& scene, const std::filesystem::path& file) {
  const std::vector<std::uint8_t> bytes = encodeGlb(scene);
  writeFileAtomic(file, [&](const std::filesystem::path& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) throw Error(file, "cannot open for writing");
    const size_t n = std::fwrite(bytes.data(), 1, bytes.size(), f);
    const bool ok = std::fclose(f) == 0 && n == bytes.size();
    if (!ok) throw Error(file, "cannot write (disk full?)");
  });
  SceneWriteResult r;
  r.file = file;
  r.bytes = bytes.size();
  r.triangles = scene.triangleCount();
  r.meshes = scene.meshes.size();
  r.materials = scene.materials.size();
  r.textures = scene.textures.size();
  r.edges = scene.edges.size();
  return r;
}

}  // namespace mfcalib::sim
