// glTF 2.0 (.gltf / .glb) -> flattened world-space triangles, through tinygltf (Debian's shared
// build, which decodes images with stb_image). Every failure becomes one mfcalib::Error line naming
// the file; recoverable problems (a texture that does not decode, a point or line primitive) become
// warnings in SceneStats so that a scene exported from a DCC tool still loads.
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>

#include "mfcalib/core/error.hpp"
#include "scene/gltf_private.hpp"
#include "scene/internal.hpp"

namespace mfcalib::sim::detail {
namespace {

namespace fs = std::filesystem;

/// Extensions that may be *required* without changing what the simulator sees (or that the
/// generic accessor reader handles: KHR_mesh_quantization's normalised integer attributes).
bool requiredExtensionSupported(const std::string& name) {
  return name == "KHR_mesh_quantization" || name == "KHR_lights_punctual" ||
         name.rfind("KHR_materials_", 0) == 0;
}

Wrap toWrap(int mode) {
  if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return Wrap::kClamp;
  if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return Wrap::kMirror;
  return Wrap::kRepeat;
}

Eigen::Matrix4d localTransform(const tinygltf::Node& node) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = node.matrix[static_cast<size_t>(c * 4 + r)];  // column-major
    return M;
  }
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) {
    T.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (node.rotation.size() == 4) {  // glTF order x y z w
    T.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1],
                                node.rotation[2]).normalized());
  }
  if (node.scale.size() == 3) T.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return T.matrix();
}

/// Rigid part of a node's world matrix (sensor poses must be rigid; scale is dropped with a warning).
/// A sensor scaled to zero (its orientation is then undefined) or placed beyond kMaxCoordinateM is
/// refused: the first gave a 0-point capture, the second tripped an Embree assertion.
Isometry3d rigidPart(const fs::path& file, const Eigen::Matrix4d& M, const std::string& what, SceneStats* stats) {
  if (!M.allFinite()) throw Error(file, what + " node: its transform is not finite");
  const Eigen::Vector3d position = M.topRightCorner<3, 1>();
  if (position.cwiseAbs().maxCoeff() > kMaxCoordinateM)
    throw Error(file, what + " node is " + beyondCoordinateRange(position.norm()));
  Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s.minCoeff() > 1e-9 * std::max(1.0, s.maxCoeff())))
    throw Error(file, what + " node (or a parent) is scaled to zero along an axis: its orientation is undefined");
  if ((s.array() - 1.0).abs().maxCoeff() > 1e-6) {
    stats->warnings.push_back(what + " node is scaled; its scale is ignored for the sensor pose");
  }
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    stats->warnings.push_back(what + " node is mirrored; the mirror is ignored for the sensor pose");
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  Isometry3d T = Isometry3d::Identity();
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

class Loader {
 public:
  Loader(const fs::path& file, tinygltf::Model& model, std::size_t input_bytes, SceneData* out)
      : file_(file), model_(model), out_(*out) {
    triangle_budget_ = std::max(kMinTriangleBudget, kTrianglesPerFileByte * input_bytes);
    texel_budget_ = std::max(kMinTexelBudget, kTexelsPerFileByte * input_bytes);
  }

  void run() {
    checkExtensions();
    loadMaterials();
    traverseScene();
    chooseRig();
    if (out_.indices.empty()) {
      throw Error(file_, "no triangle geometry in the default scene" +
                             std::string(skipped_primitives_ ? " (only point/line primitives)" : ""));
    }
    if (with_area_ == 0) {
      // Rays can hit nothing: the simulation would "succeed" with an empty cloud and a black image.
      throw Error(file_, "all " + std::to_string(out_.indices.size() / 3) +
                             " triangles are degenerate (zero area): nothing for the sensors to see");
    }
    out_.stats.triangles = out_.indices.size() / 3;
    out_.stats.instances = out_.object_names.size() - 1;
    out_.stats.materials = out_.materials.size();
    out_.stats.textures = out_.textures.size();
  }

 private:
  void checkExtensions() {
    for (const std::string& ext : model_.extensionsRequired) {
      if (!requiredExtensionSupported(ext)) {
        throw Error(file_, "requires the glTF extension " + ext +
                               ", which is not supported (re-export without it)");
      }
    }
    for (const std::string& ext : model_.extensionsUsed) {
      if (ext == "KHR_texture_transform") {
        out_.stats.warnings.push_back("KHR_texture_transform is ignored (UVs used as stored)");
      }
    }
  }

  void loadMaterials() {
    // Textures: one decoded copy per glTF texture (sampler wrap modes differ per texture).
    for (size_t t = 0; t < model_.textures.size(); ++t) {
      const tinygltf::Texture& gt = model_.textures[t];
      Texture tex;
      tex.name = gt.name;
      if (gt.sampler >= 0 && static_cast<size_t>(gt.sampler) < model_.samplers.size()) {
        tex.wrap_s = toWrap(model_.samplers[static_cast<size_t>(gt.sampler)].wrapS);
        tex.wrap_t = toWrap(model_.samplers[static_cast<size_t>(gt.sampler)].wrapT);
      }
      const tinygltf::Image* img = nullptr;
      if (gt.source >= 0 && static_cast<size_t>(gt.source) < model_.images.size()) {
        img = &model_.images[static_cast<size_t>(gt.source)];
      }
      if (img != nullptr && tex.name.empty()) tex.name = img->uri.empty() ? img->name : img->uri;
      const double texels = img == nullptr ? 0.0 : static_cast<double>(img->width) * img->height;
      if (img != nullptr && texels > static_cast<double>(texel_budget_ - texel_copies_)) {
        // Every texture keeps its own copy: many textures of one large image would multiply it.
        out_.stats.warnings.push_back("texture " + std::to_string(t) + " ('" + tex.name + "') is beyond the scene's " +
                                      std::to_string(texel_budget_ >> 20) + " M texel budget; grey used instead");
        tex.width = tex.height = 1;
        tex.rgba = {188, 188, 188, 255};
      } else if (img == nullptr || img->image.empty() || img->width <= 0 || img->height <= 0) {
        out_.stats.warnings.push_back(
            "texture " + std::to_string(t) + " ('" + tex.name + "') " +
            (img == nullptr ? "has no image" : "image is missing or empty") + "; grey used instead");
        tex.width = tex.height = 1;
        tex.rgba = {188, 188, 188, 255};  // sRGB 188 = linear 0.5
      } else {
        convertImage(*img, &tex);
        texel_copies_ += static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height);
      }
      tex.mean_luminance = meanLuminance(tex);
      const std::size_t n_texels = static_cast<std::size_t>(tex.width) * static_cast<std::size_t>(tex.height);
      if (n_texels <= kMaxLinearTexels - linear_texels_) {
        tex.linear = linearTexels(tex);
        linear_texels_ += n_texels;
      }
      out_.textures.push_back(std::move(tex));
    }
    for (const tinygltf::Material& gm : model_.materials) {
      Material m;
      m.name = gm.name;
      const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
      if (f.size() == 4) m.base_color = Eigen::Vector4d(f[0], f[1], f[2], f[3]).cast<float>();
      const auto& bt = gm.pbrMetallicRoughness.baseColorTexture;
      if (bt.index >= 0) {
        if (static_cast<size_t>(bt.index) < out_.textures.size()) {
          m.texture = bt.index;
          if (bt.texCoord != 0) {
            out_.stats.warnings.push_back("material '" + m.name + "' uses TEXCOORD_" +
                                          std::to_string(bt.texCoord) + "; TEXCOORD_0 used");
          }
        } else {
          out_.stats.warnings.push_back("material '" + m.name + "' refers to a missing texture");
        }
      }
      readExtras(gm.extras, &m);
      out_.materials.push_back(std::move(m));
    }
    // The default material (glTF primitives without one): neutral grey rather than the spec's
    // white, so an untextured scene neither saturates the camera nor the LiDAR.
    default_material_ = static_cast<uint32_t>(out_.materials.size());
    Material grey;
    grey.name = "default";
    out_.materials.push_back(grey);
  }

  void readExtras(const tinygltf::Value& extras, Material* m) {
    if (!extras.IsObject()) return;
    if (extras.Has("lidar_reflectivity")) {
      const tinygltf::Value& v = extras.Get("lidar_reflectivity");
      if (!v.IsNumber() || v.GetNumberAsDouble() < 0.0 || v.GetNumberAsDouble() > 1.0) {
        throw Error(file_, "material '" + m->name + "': extras.lidar_reflectivity must be a number in [0,1]");
      }
      m->lidar_reflectivity = static_cast<float>(v.GetNumberAsDouble());
    }
    auto readBool = [&](const char* key, bool* value) {
      if (!extras.Has(key)) return;
      const tinygltf::Value& v = extras.Get(key);
      if (v.IsBool()) {
        *value = v.Get<bool>();
      } else if (v.IsNumber()) {  // Blender custom properties are often 0/1 integers
        *value = v.GetNumberAsDouble() != 0.0;
      } else {
        throw Error(file_, "material '" + m->name + "': extras." + key + " must be a boolean");
      }
    };
    readBool("retroreflective", &m->retroreflective);
    readBool("reflectivity_from_texture", &m->reflectivity_from_texture);
  }

  void convertImage(const tinygltf::Image& img, Texture* tex) {
    tex->width = img.width;
    tex->height = img.height;
    const size_t n = static_cast<size_t>(img.width) * static_cast<size_t>(img.height);
    const int comp = img.component;
    const int bytes = img.bits == 16 ? 2 : 1;
    if (comp < 1 || comp > 4 || img.image.size() < n * static_cast<size_t>(comp * bytes)) {
      out_.stats.warnings.push_back("texture '" + tex->name + "' has an unexpected pixel layout; grey used");
      tex->width = tex->height = 1;
      tex->rgba = {188, 188, 188, 255};
      return;
    }
    tex->rgba.resize(n * 4);
    for (size_t i = 0; i < n; ++i) {
      std::array<uint8_t, 4> px = {0, 0, 0, 255};
      for (int c = 0; c < comp; ++c) {
        const size_t o = (i * static_cast<size_t>(comp) + static_cast<size_t>(c)) * static_cast<size_t>(bytes);
        px[static_cast<size_t>(c)] = bytes == 2 ? img.image[o + 1] : img.image[o];  // 16-bit: little-endian high byte
      }
      if (comp <= 2) {  // grey (+alpha)
        px[3] = comp == 2 ? px[1] : 255;
        px[1] = px[2] = px[0];
      }
      std::memcpy(&tex->rgba[i * 4], px.data(), 4);
    }
  }

  void traverseScene() {
    out_.object_names.push_back("");
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      int s = model_.defaultScene;
      if (s < 0 || static_cast<size_t>(s) >= model_.scenes.size()) s = 0;
      roots = model_.scenes[static_cast<size_t>(s)].nodes;
    } else {  // no scenes: every node that is nobody's child
      std::vector<bool> child(model_.nodes.size(), false);
      for (const auto& n : model_.nodes)
        for (int c : n.children)
          if (c >= 0 && static_cast<size_t>(c) < child.size()) child[static_cast<size_t>(c)] = true;
      for (size_t i = 0; i < child.size(); ++i)
        if (!child[i]) roots.push_back(static_cast<int>(i));
    }
    checkTree(roots);
    checkTriangleBudget(roots);
    visiting_.assign(model_.nodes.size(), false);
    for (int r : roots) visit(r, Eigen::Matrix4d::Identity());
    if (skipped_primitives_ > 0) {
      out_.stats.warnings.push_back(std::to_string(skipped_primitives_) +
                                    " non-triangle primitive(s) (points/lines) skipped");
    }
  }

  /// glTF 2.0 (section 3.5.2): the nodes form disjoint trees; a node has at most one parent and a
  /// scene's roots have none. A node graph that shares children (a DAG) would be walked once per
  /// path: 40 levels of 2 children each is 2^40 visits from a file of a few kilobytes.
  void checkTree(const std::vector<int>& roots) {
    std::vector<int> parent(model_.nodes.size(), -1);
    for (size_t p = 0; p < model_.nodes.size(); ++p) {
      for (int c : model_.nodes[p].children) {
        if (c < 0 || static_cast<size_t>(c) >= model_.nodes.size())
          throw Error(file_, "node " + std::to_string(p) + " has child " + std::to_string(c) +
                                 ", which does not exist");
        int& mine = parent[static_cast<size_t>(c)];
        if (mine >= 0)
          throw Error(file_, "node " + std::to_string(c) + " has two parents (nodes " + std::to_string(mine) + " and " +
                                 std::to_string(p) + "): glTF nodes must form a tree");
        mine = static_cast<int>(p);
      }
    }
    std::vector<bool> seen(model_.nodes.size(), false);
    for (int r : roots) {
      if (r < 0 || static_cast<size_t>(r) >= model_.nodes.size())
        throw Error(file_, "the scene's root node " + std::to_string(r) + " does not exist");
      if (parent[static_cast<size_t>(r)] >= 0)
        throw Error(file_, "the scene's root node " + std::to_string(r) + " is also a child of node " +
                               std::to_string(parent[static_cast<size_t>(r)]));
      if (seen[static_cast<size_t>(r)]) throw Error(file_, "the scene lists root node " + std::to_string(r) + " twice");
      seen[static_cast<size_t>(r)] = true;
    }
  }

  /// Before anything is copied: the triangles of every mesh instance the traversal will flatten
  /// (each node once: checkTree made it a forest), from the accessor counts alone.
  void checkTriangleBudget(const std::vector<int>& roots) {
    std::vector<double> per_mesh(model_.meshes.size(), -1.0);
    double total = 0.0;
    std::vector<int> stack(roots.begin(), roots.end());
    while (!stack.empty()) {
      const tinygltf::Node& node = model_.nodes[static_cast<size_t>(stack.back())];
      stack.pop_back();
      stack.insert(stack.end(), node.children.begin(), node.children.end());
      if (node.mesh < 0 || static_cast<size_t>(node.mesh) >= model_.meshes.size()) continue;
      double& n = per_mesh[static_cast<size_t>(node.mesh)];
      if (n < 0.0) {
        n = 0.0;
        const tinygltf::Mesh& mesh = model_.meshes[static_cast<size_t>(node.mesh)];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
          const tinygltf::Primitive& prim = mesh.primitives[p];
          const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
          if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
              mode != TINYGLTF_MODE_TRIANGLE_FAN)
            continue;
          const bool indexed = prim.indices >= 0;
          const int acc = indexed ? prim.indices : attribute(prim, "POSITION");
          if (acc < 0) continue;  // no POSITION: skipped with a warning later
          // The count must be backed by bytes before it is believed (AccessorReader checks that).
          const std::string what =
              "mesh '" + mesh.name + "' primitive " + std::to_string(p) + (indexed ? " indices" : " POSITION");
          n += static_cast<double>(triangleCount(mode, AccessorReader(model_, acc, file_, what).count()));
        }
      }
      total += n;
    }
    if (total > static_cast<double>(triangle_budget_))
      throw Error(file_, "the scene flattens to " + std::to_string(static_cast<long long>(total)) +
                             " triangles, over the " +
                             std::to_string(triangle_budget_) +
                             " this file may make (node instances are copied; the limit grows with the file's size)");
  }

  static int attribute(const tinygltf::Primitive& prim, const char* name) {
    const auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  }

  void visit(int index, const Eigen::Matrix4d& parent) {
    if (index < 0 || static_cast<size_t>(index) >= model_.nodes.size()) {
      throw Error(file_, "node " + std::to_string(index) + " does not exist");
    }
    if (visiting_[static_cast<size_t>(index)]) {
      throw Error(file_, "node hierarchy has a cycle through node " + std::to_string(index));
    }
    visiting_[static_cast<size_t>(index)] = true;
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(index)];
    const Eigen::Matrix4d M = parent * localTransform(node);
    if (!M.allFinite())
      throw Error(file_, "node " + std::to_string(index) + " ('" + node.name + "'): its transform is not finite");
    const std::string name = lower(node.name);
    if (name == "lidar") lidar_nodes_.push_back(M);
    if (name == "camera") camera_nodes_.push_back({M, node.camera});
    if (node.camera >= 0) glcamera_nodes_.push_back({M, node.camera});
    if (node.mesh >= 0) addMesh(node, M);
    for (int c : node.children) visit(c, M);
    visiting_[static_cast<size_t>(index)] = false;
  }

  void addMesh(const tinygltf::Node& node, const Eigen::Matrix4d& M) {
    if (static_cast<size_t>(node.mesh) >= model_.meshes.size()) {
      throw Error(file_, "node '" + node.name + "' refers to missing mesh " + std::to_string(node.mesh));
    }
    const tinygltf::Mesh& mesh = model_.meshes[static_cast<size_t>(node.mesh)];
    const uint32_t object = static_cast<uint32_t>(out_.object_names.size());
    std::string oname = !node.name.empty() ? node.name : !mesh.name.empty() ? mesh.name
                                                        : "mesh" + std::to_string(node.mesh);
    bool any = false;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      any |= addPrimitive(mesh, p, M, object);
    }
    if (any) out_.object_names.push_back(oname);
  }

  bool addPrimitive(const tinygltf::Mesh& mesh, size_t p, const Eigen::Matrix4d& M, uint32_t object) {
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const std::string what = "mesh '" + mesh.name + "' primitive " + std::to_string(p);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++skipped_primitives_;
      return false;
    }
    auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) {
      out_.stats.warnings.push_back(what + " has no POSITION; skipped");
      return false;
    }
    AccessorReader pos(model_, pos_it->second, file_, what + " POSITION");
    if (pos.components() != 3) throw Error(file_, what + ": POSITION is not VEC3");
    const size_t nv = pos.count();
    const uint32_t base = static_cast<uint32_t>(out_.positions.size());
    const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = M.topRightCorner<3, 1>();
    // Counted before anything is copied: instancing lets a small file name any number of triangles.
    const size_t triangles = triangleCount(mode, prim.indices >= 0 ? indexCount(prim, what) : nv);
    if (triangles > triangle_budget_ - emitted_triangles_)
      throw Error(file_, what + ": the scene flattens to more than " + std::to_string(triangle_budget_) +
                             " triangles (node instances are copied; the limit grows with the file's size)");
    emitted_triangles_ += triangles;
    for (size_t i = 0; i < nv; ++i) {
      const Eigen::Vector3d v(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2));
      const Eigen::Vector3d wd = A * v + t;
      if (!wd.allFinite()) throw Error(file_, what + ": non-finite vertex position");
      if (wd.cwiseAbs().maxCoeff() > kMaxCoordinateM)
        throw Error(file_, what + ": a vertex lies " + beyondCoordinateRange(wd.norm()));
      const Eigen::Vector3f w = wd.cast<float>();
      out_.positions.push_back(w);
      out_.bounds.extend(w);
    }
    auto uv_it = prim.attributes.find("TEXCOORD_0");
    if (uv_it != prim.attributes.end()) {
      AccessorReader uv(model_, uv_it->second, file_, what + " TEXCOORD_0");
      if (uv.components() != 2 || uv.count() != nv) throw Error(file_, what + ": TEXCOORD_0 does not match POSITION");
      for (size_t i = 0; i < nv; ++i) out_.uvs.emplace_back(uv.get(i, 0), uv.get(i, 1));
    } else {
      out_.uvs.resize(out_.positions.size(), Eigen::Vector2f::Zero());
    }
    // Vertex indices of the primitive (implicit 0..n-1 when non-indexed).
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      AccessorReader ir(model_, prim.indices, file_, what + " indices");
      if (!ir.isIndexType() || ir.components() != 1) throw Error(file_, what + ": indices are not unsigned SCALAR");
      idx.resize(ir.count());
      for (size_t i = 0; i < ir.count(); ++i) {
        idx[i] = ir.index(i);
        if (idx[i] >= nv) throw Error(file_, what + ": index " + std::to_string(idx[i]) + " out of range");
      }
    } else {
      idx.resize(nv);
      for (size_t i = 0; i < nv; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    uint32_t material = default_material_;
    if (prim.material >= 0) {
      if (static_cast<size_t>(prim.material) >= model_.materials.size()) {
        throw Error(file_, what + ": material " + std::to_string(prim.material) + " does not exist");
      }
      material = static_cast<uint32_t>(prim.material);
    }
    const size_t before = out_.indices.size();
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
      out_.indices.insert(out_.indices.end(), {base + a, base + b, base + c});
      out_.tri_material.push_back(material);
      out_.tri_object.push_back(object);
      const Eigen::Vector3f& pa = out_.positions[base + a];
      if ((out_.positions[base + b] - pa).cross(out_.positions[base + c] - pa).squaredNorm() > 0.0f) ++with_area_;
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (size_t i = 0; i + 2 < idx.size(); i += 3) emit(idx[i], idx[i + 1], idx[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < idx.size(); ++i) {
        if (i % 2 == 0) emit(idx[i], idx[i + 1], idx[i + 2]);
        else emit(idx[i + 1], idx[i], idx[i + 2]);
      }
    } else {
      for (size_t i = 1; i + 1 < idx.size(); ++i) emit(idx[0], idx[i], idx[i + 1]);
    }
    return out_.indices.size() > before;
  }

  static size_t triangleCount(int mode, size_t n) {
    if (mode == TINYGLTF_MODE_TRIANGLES) return n / 3;
    return n >= 3 ? n - 2 : 0;  // strip or fan
  }

  size_t indexCount(const tinygltf::Primitive& prim, const std::string& what) const {
    if (prim.indices < 0 || static_cast<size_t>(prim.indices) >= model_.accessors.size())
      throw Error(file_, what + " indices: accessor " + std::to_string(prim.indices) + " does not exist");
    return model_.accessors[static_cast<size_t>(prim.indices)].count;
  }

  void chooseRig() {
    Rig& rig = out_.rig;
    bool have_lidar = false, have_camera = false;
    if (lidar_nodes_.size() > 1) out_.stats.warnings.push_back("several nodes named 'lidar'; the first is used");
    if (camera_nodes_.size() > 1) out_.stats.warnings.push_back("several nodes named 'camera'; the first is used");
    if (!lidar_nodes_.empty()) {
      rig.T_world_lidar = rigidPart(file_, lidar_nodes_.front(), "lidar", &out_.stats);
      have_lidar = true;
    }
    std::pair<Eigen::Matrix4d, int> cam;
    if (!camera_nodes_.empty()) {
      cam = camera_nodes_.front();
      have_camera = true;
    } else if (glcamera_nodes_.size() == 1) {  // e.g. Blender's "Camera" renamed: the only glTF camera
      cam = glcamera_nodes_.front();
      have_camera = true;
    }
    if (have_camera) {
      // glTF camera frame: looks down -z, y up, x right -> computer vision: z forward, y down.
      Isometry3d T_gltf_cv = Isometry3d::Identity();
      T_gltf_cv.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
      rig.T_world_camera = rigidPart(file_, cam.first, "camera", &out_.stats) * T_gltf_cv;
      if (cam.second >= 0 && static_cast<size_t>(cam.second) < model_.cameras.size()) {
        const tinygltf::Camera& c = model_.cameras[static_cast<size_t>(cam.second)];
        if (c.type == "perspective") {
          rig.camera_yfov = c.perspective.yfov;
          rig.camera_aspect = c.perspective.aspectRatio;
        }
      }
    }
    rig.valid = have_lidar && have_camera;
    out_.rig_has_lidar = have_lidar;
    out_.rig_has_camera = have_camera;
    if (have_lidar || have_camera) rig.source = "gltf nodes";
  }

  const fs::path& file_;
  tinygltf::Model& model_;
  SceneData& out_;
  uint32_t default_material_ = 0;
  size_t skipped_primitives_ = 0;
  size_t triangle_budget_ = kMinTriangleBudget, emitted_triangles_ = 0, with_area_ = 0;
  size_t texel_budget_ = kMinTexelBudget, texel_copies_ = 0, linear_texels_ = 0;
  std::vector<bool> visiting_;
  std::vector<Eigen::Matrix4d> lidar_nodes_;
  std::vector<std::pair<Eigen::Matrix4d, int>> camera_nodes_, glcamera_nodes_;
};

}  // namespace

SceneData loadGltf(const fs::path& file) {
  std::string ext = lower(file.extension().string());
  if (ext != ".gltf" && ext != ".glb") {
    throw Error(file, "not a glTF scene (expected a .gltf or .glb file)");
  }
  GltfSource source;
  readGltfSource(file, ext == ".glb", &source);
  SceneData data;
  tinygltf::TinyGLTF reader;
  tinygltf::Model model;
  ImageLoaderContext image_context{&data.stats.warnings, &model};
  image_context.texel_budget = std::max(kMinTexelBudget, kTexelsPerFileByte * source.bytes.size());
  reader.SetImageLoader(&tolerantImageLoader, &image_context);
  reader.SetFsCallbacks(confinedFsCallbacks(&source));
  std::string err, warn;
  bool ok = false;
  const auto* bytes = reinterpret_cast<const unsigned char*>(source.bytes.data());
  const auto length = static_cast<unsigned int>(source.bytes.size());
  try {
    ok = source.binary ? reader.LoadBinaryFromMemory(&model, &err, &warn, bytes, length, source.folder.string())
                       : reader.LoadASCIIFromString(&model, &err, &warn, source.bytes.data(), length,
                                                    source.folder.string());
  } catch (const std::exception& e) {  // nlohmann::json can throw on pathological input
    throw Error(file, std::string("cannot parse glTF: ") + e.what());
  }
  if (!source.refusals.empty()) throw Error(file, oneLine(source.refusals.front()));
  if (!ok) {
    std::string msg = oneLine(err.empty() ? warn : err);
    throw Error(file, "cannot load glTF: " + (msg.empty() ? std::string("unknown error") : msg));
  }
  if (!warn.empty()) data.stats.warnings.push_back("tinygltf: " + oneLine(warn));
  Loader(file, model, source.bytes.size() + source.external_bytes, &data).run();
  return data;
}

}  // namespace mfcalib::sim::detail
