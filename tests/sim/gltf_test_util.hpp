#pragma once
// Small glTF scenes written from a test through tinygltf (Debian's shared library, which the sim
// library links). A GltfBuilder holds a tinygltf::Model with one buffer; meshes, materials, textures,
// nodes and cameras are appended, then the model is written as .gltf (buffers and images embedded
// unless asked otherwise) or .glb. Tests of the scene loader, the camera and the LiDAR use it.
#include <tiny_gltf.h>
#include <unistd.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mfcalib::test {

class GltfBuilder {
 public:
  tinygltf::Model model;

  GltfBuilder() {
    model.asset.version = "2.0";
    model.asset.generator = "mfcalib tests";
    model.buffers.emplace_back();
    model.scenes.emplace_back();
    model.defaultScene = 0;
  }

  /// Appends bytes to buffer 0 (4-byte aligned) as a new bufferView; returns its index.
  int addView(const void* data, size_t bytes, int stride = 0) {
    auto& buf = model.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    view.byteStride = static_cast<size_t>(stride);
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
  }

  int addAccessor(int view, int component_type, int type, size_t count, size_t offset = 0) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.byteOffset = offset;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }

  struct MeshSpec {
    std::vector<Eigen::Vector3f> positions;
    std::vector<std::uint32_t> indices;  ///< empty = non-indexed
    std::vector<Eigen::Vector2f> uvs;    ///< empty = no TEXCOORD_0
    int material = -1;
    int index_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;  ///< UNSIGNED_BYTE / SHORT / INT
    bool interleaved = false;  ///< positions and uvs in one strided bufferView
    int mode = TINYGLTF_MODE_TRIANGLES;
    std::string name = "mesh";
  };

  int addMesh(const MeshSpec& s) {
    tinygltf::Primitive prim;
    prim.mode = s.mode;
    prim.material = s.material;
    const size_t n = s.positions.size();
    const bool has_uv = !s.uvs.empty();
    if (s.interleaved) {
      const int stride = has_uv ? 20 : 16;  // 16: padding, so the stride differs from the element size
      std::vector<unsigned char> bytes(n * static_cast<size_t>(stride), 0);
      for (size_t i = 0; i < n; ++i) {
        std::memcpy(&bytes[i * stride], s.positions[i].data(), 12);
        if (has_uv) std::memcpy(&bytes[i * stride + 12], s.uvs[i].data(), 8);
      }
      const int view = addView(bytes.data(), bytes.size(), stride);
      prim.attributes["POSITION"] = addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n, 0);
      if (has_uv) prim.attributes["TEXCOORD_0"] = addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n, 12);
    } else {
      const int pv = addView(s.positions.data(), n * 12);
      prim.attributes["POSITION"] = addAccessor(pv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
      if (has_uv) {
        const int uvv = addView(s.uvs.data(), n * 8);
        prim.attributes["TEXCOORD_0"] = addAccessor(uvv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
      }
    }
    // glTF requires min/max on POSITION.
    auto& pa = model.accessors[static_cast<size_t>(prim.attributes["POSITION"])];
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
    for (const auto& p : s.positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    pa.minValues = {lo.x(), lo.y(), lo.z()};
    pa.maxValues = {hi.x(), hi.y(), hi.z()};
    if (!s.indices.empty()) {
      std::vector<unsigned char> bytes;
      const int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(s.index_type));
      for (std::uint32_t i : s.indices) {
        for (int b = 0; b < size; ++b) bytes.push_back(static_cast<unsigned char>((i >> (8 * b)) & 0xFF));
      }
      prim.indices = addAccessor(addView(bytes.data(), bytes.size()), s.index_type, TINYGLTF_TYPE_SCALAR,
                                 s.indices.size());
    }
    tinygltf::Mesh mesh;
    mesh.name = s.name;
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    return static_cast<int>(model.meshes.size()) - 1;
  }

  /// Base colour factor (linear RGBA), optional texture and extras (e.g. lidar_reflectivity).
  int addMaterial(const Eigen::Vector4d& base_color, int texture = -1,
                  const tinygltf::Value::Object& extras = {}, const std::string& name = "") {
    tinygltf::Material m;
    m.name = name;
    m.pbrMetallicRoughness.baseColorFactor = {base_color[0], base_color[1], base_color[2], base_color[3]};
    m.pbrMetallicRoughness.baseColorTexture.index = texture;
    if (!extras.empty()) m.extras = tinygltf::Value(extras);
    model.materials.push_back(m);
    return static_cast<int>(model.materials.size()) - 1;
  }

  /// RGBA8 texture, sRGB-encoded, top row first. uri empty = embedded; else written beside the .gltf.
  int addTexture(int width, int height, const std::vector<std::uint8_t>& rgba, const std::string& uri = "",
                 int wrap = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) {
    tinygltf::Image img;
    img.width = width;
    img.height = height;
    img.component = 4;
    img.bits = 8;
    img.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    img.image = rgba;
    img.mimeType = "image/png";
    img.uri = uri;
    img.name = "tex" + std::to_string(model.images.size());
    model.images.push_back(img);
    tinygltf::Sampler sampler;
    sampler.wrapS = sampler.wrapT = wrap;
    model.samplers.push_back(sampler);
    tinygltf::Texture tex;
    tex.source = static_cast<int>(model.images.size()) - 1;
    tex.sampler = static_cast<int>(model.samplers.size()) - 1;
    model.textures.push_back(tex);
    return static_cast<int>(model.textures.size()) - 1;
  }

  int addPerspectiveCamera(double yfov, double aspect) {
    tinygltf::Camera c;
    c.type = "perspective";
    c.perspective.yfov = yfov;
    c.perspective.aspectRatio = aspect;
    c.perspective.znear = 0.01;
    model.cameras.push_back(c);
    return static_cast<int>(model.cameras.size()) - 1;
  }

  /// A node with a local transform (TRS, or a column-major matrix when as_matrix); parent -1 = root.
  int addNode(const std::string& name, int mesh = -1, const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity(),
              int parent = -1, bool as_matrix = false, int camera = -1) {
    tinygltf::Node n;
    n.name = name;
    n.mesh = mesh;
    n.camera = camera;
    if (as_matrix) {
      const Eigen::Matrix4d M = T.matrix();
      n.matrix.assign(M.data(), M.data() + 16);  // Eigen is column-major like glTF
    } else {
      const Eigen::Quaterniond q(T.linear());
      n.translation = {T.translation().x(), T.translation().y(), T.translation().z()};
      n.rotation = {q.x(), q.y(), q.z(), q.w()};
    }
    model.nodes.push_back(n);
    const int id = static_cast<int>(model.nodes.size()) - 1;
    if (parent < 0) {
      model.scenes[0].nodes.push_back(id);
    } else {
      model.nodes[static_cast<size_t>(parent)].children.push_back(id);
    }
    return id;
  }

  /// Adds "lidar" and "camera" nodes (camera pose given in the computer-vision frame).
  void addRig(const Eigen::Isometry3d& T_world_lidar, const Eigen::Isometry3d& T_world_camera_cv) {
    Eigen::Isometry3d T_cv_gltf = Eigen::Isometry3d::Identity();
    T_cv_gltf.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    addNode("lidar", -1, T_world_lidar);
    addNode("camera", -1, T_world_camera_cv * T_cv_gltf);
  }

  /// Writes .glb (binary) or .gltf (buffers embedded as data URIs unless external_buffers).
  void write(const std::filesystem::path& file, bool external_buffers = false, bool external_images = false) {
    const bool binary = file.extension() == ".glb";
    if (external_buffers && !binary) model.buffers[0].uri = file.stem().string() + ".bin";
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToFile(&model, file.string(), !external_images, !external_buffers || binary,
                                     true, binary)) {
      throw std::runtime_error("cannot write " + file.string());
    }
  }
};

/// Two triangles spanning the rectangle origin + s*ex + t*ey, s,t in [0,1], with UVs (s, t).
inline GltfBuilder::MeshSpec quadMesh(const Eigen::Vector3f& origin, const Eigen::Vector3f& ex,
                                      const Eigen::Vector3f& ey, int material = -1) {
  GltfBuilder::MeshSpec s;
  s.positions = {origin, origin + ex, origin + ex + ey, origin + ey};
  s.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  s.indices = {0, 1, 2, 0, 2, 3};
  s.material = material;
  return s;
}

/// A fresh, empty folder under the system temp dir for one test (the pid keeps parallel runs apart).
inline std::filesystem::path testDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mfcalib_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace mfcalib::test
