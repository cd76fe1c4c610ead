#pragma once
// Private to the glTF loader (gltf.cpp, gltf_images.cpp): reading accessors with every byte range
// checked, and decoding the images tinygltf finds, within the scene's texel budget.
#include <tiny_gltf.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/core/error.hpp"

namespace mfcalib::sim::detail {

/// The text on one line (tinygltf's messages hold newlines).
std::string oneLine(const std::string& text);

/// What the image callback needs: where warnings go, and the model being parsed (its buffers).
struct ImageLoaderContext {
  std::vector<std::string>* warnings = nullptr;
  const tinygltf::Model* model = nullptr;
  std::size_t texel_budget = 0;  ///< texels all textures may decode to (kMinTexelBudget, kTexelsPerFileByte)
  std::size_t texels = 0;        ///< decoded so far
};

/// tinygltf's image callback: decodes with its stb_image, within the texel budget, after checking
/// the bytes lie inside their buffer; a failure becomes a warning and a grey texture, not an error.
bool tolerantImageLoader(tinygltf::Image* image, int index, std::string* err, std::string* warn, int req_width,
                         int req_height, const unsigned char* bytes, int size, void* user);

/// Reads accessor elements as float (normalised integers scaled per the spec) or as indices,
/// honouring byteStride, with every byte range checked against its buffer.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, int index, const std::filesystem::path& file,
                 const std::string& what) {
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) {
      throw Error(file, what + ": accessor " + std::to_string(index) + " does not exist");
    }
    const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    if (a.sparse.isSparse) throw Error(file, name + ": sparse accessors are not supported");
    count_ = a.count;
    if (a.bufferView < 0 && count_ > 0) {
      // The spec reads it as count zeros (meant for sparse accessors, which are not supported):
      // data no byte backs, so a huge count would cost memory and time for nothing.
      throw Error(file, name + ": no bufferView (its " + std::to_string(count_) +
                            " elements would all be zero; sparse accessors are not supported)");
    }
    components_ = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
    component_size_ = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    type_ = a.componentType;
    normalized_ = a.normalized;
    if (components_ <= 0 || component_size_ <= 0) {
      throw Error(file, name + ": invalid type or component type");
    }
    if (a.bufferView < 0) {  // count 0: nothing to read
      base_ = nullptr;
      return;
    }
    if (static_cast<size_t>(a.bufferView) >= model.bufferViews.size()) {
      throw Error(file, name + ": bufferView " + std::to_string(a.bufferView) + " does not exist");
    }
    const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(a.bufferView)];
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size()) {
      throw Error(file, name + ": buffer " + std::to_string(view.buffer) + " does not exist");
    }
    const tinygltf::Buffer& buffer = model.buffers[static_cast<size_t>(view.buffer)];
    const int stride = a.ByteStride(view);
    if (stride <= 0) throw Error(file, name + ": invalid byteStride");
    stride_ = static_cast<size_t>(stride);
    const size_t element = static_cast<size_t>(components_ * component_size_);
    // Overflow-safe: a count chosen so that stride * count wraps must not pass the check.
    size_t needed = 0, view_end = 0;
    const bool wraps = count_ > 0 && (__builtin_mul_overflow(stride_, count_ - 1, &needed) ||
                                      __builtin_add_overflow(needed, element, &needed) ||
                                      __builtin_add_overflow(needed, a.byteOffset, &needed));
    if (wraps || needed > view.byteLength || __builtin_add_overflow(view.byteOffset, view.byteLength, &view_end) ||
        view_end > buffer.data.size()) {
      throw Error(file, name + ": " + std::to_string(count_) +
                            " elements read past the end of its buffer (truncated or corrupt buffer)");
    }
    base_ = buffer.data.data() + view.byteOffset + a.byteOffset;
  }

  size_t count() const { return count_; }
  int components() const { return components_; }

  float get(size_t i, int c) const {
    if (base_ == nullptr) return 0.0f;
    const unsigned char* p = base_ + i * stride_ + static_cast<size_t>(c * component_size_);
    switch (type_) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
      case TINYGLTF_COMPONENT_TYPE_DOUBLE: return static_cast<float>(load<double>(p));
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        return norm(load<int8_t>(p), 127.0f, true);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return norm(load<uint8_t>(p), 255.0f, false);
      case TINYGLTF_COMPONENT_TYPE_SHORT: return norm(load<int16_t>(p), 32767.0f, true);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return norm(load<uint16_t>(p), 65535.0f, false);
      case TINYGLTF_COMPONENT_TYPE_INT: return static_cast<float>(load<int32_t>(p));
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return static_cast<float>(load<uint32_t>(p));
      default: return 0.0f;
    }
  }

  /// Index value; only unsigned integer component types are valid for indices.
  bool isIndexType() const {
    return type_ == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
           type_ == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
           type_ == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }
  uint32_t index(size_t i) const {
    if (base_ == nullptr) return 0;
    const unsigned char* p = base_ + i * stride_;
    if (type_ == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) return load<uint8_t>(p);
    if (type_ == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) return load<uint16_t>(p);
    return load<uint32_t>(p);
  }

 private:
  template <typename T>
  static T load(const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));  // strided data need not be aligned
    return v;
  }
  template <typename T>
  float norm(T v, float scale, bool is_signed) const {
    if (!normalized_) return static_cast<float>(v);
    const float f = static_cast<float>(v) / scale;
    return is_signed ? std::max(f, -1.0f) : f;
  }

  const unsigned char* base_ = nullptr;
  size_t count_ = 0, stride_ = 0;
  int components_ = 0, component_size_ = 0, type_ = 0;
  bool normalized_ = false;
};

}  // namespace mfcalib::sim::detail
