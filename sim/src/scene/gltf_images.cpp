// Images of a glTF scene: tinygltf's callback decodes them with stb_image, but only within the
// scene's texel budget (a small PNG may declare a huge image: checked on its header first) and only
// bytes that lie inside their buffer; what cannot be decoded becomes a warning and a grey texture,
// so that a scene exported from a DCC tool still loads.
#include "scene/gltf_private.hpp"
#include "scene/internal.hpp"

namespace mfcalib::sim::detail {

std::string oneLine(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

namespace {

/// tinygltf 2.7 hands an image stored in a bufferView to the callback as (buffer + byteOffset,
/// byteLength) without checking that the view lies inside its buffer (found by fuzz_gltf: stb_image
/// read past a 1370-byte GLB buffer). Bytes that start inside one of the model's buffers must end
/// inside it too; bytes from anywhere else (a data: URI, an external file) are tinygltf's own copy.
bool insideItsBuffer(const tinygltf::Model& model, const unsigned char* bytes, int size) {
  const auto begin = reinterpret_cast<std::uintptr_t>(bytes);
  for (const tinygltf::Buffer& b : model.buffers) {
    if (b.data.empty()) continue;
    const auto lo = reinterpret_cast<std::uintptr_t>(b.data.data());
    const auto hi = lo + b.data.size();
    if (begin >= lo && begin < hi) return size >= 0 && static_cast<std::uintptr_t>(size) <= hi - begin;
  }
  return true;
}

}  // namespace

bool tolerantImageLoader(tinygltf::Image* image, const int index, std::string* /*err*/,
                         std::string* /*warn*/, int req_width, int req_height,
                         const unsigned char* bytes, int size, void* user) {
  auto* context = static_cast<ImageLoaderContext*>(user);
  std::string err, warn;
  int w = 0, h = 0;
  if (!insideItsBuffer(*context->model, bytes, size)) {
    err = "its bufferView runs past the end of its buffer";
  } else if (size <= 0 || !textureDimensions(bytes, static_cast<std::size_t>(size), &w, &h)) {
    err = "not a PNG or JPEG image";
  } else if (w <= 0 || h <= 0 ||
             static_cast<double>(w) * h > static_cast<double>(context->texel_budget - context->texels)) {
    // Checked on the header, before stb_image allocates: a small PNG can declare a huge image.
    err = "it declares " + std::to_string(w) + "x" + std::to_string(h) +
          " texels, beyond what is left of the scene's " +
          std::to_string(context->texel_budget >> 20) + " M texel budget";
  } else if (tinygltf::LoadImageData(image, index, &err, &warn, req_width, req_height, bytes, size, nullptr)) {
    context->texels += static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    return true;
  }
  std::vector<std::string>* warnings = context->warnings;
  warnings->push_back("image " + std::to_string(index) + " ('" +
                      (image->uri.empty() ? image->name : image->uri) +
                      "') cannot be decoded (" + oneLine(err) + "); grey used instead");
  image->image.clear();
  image->width = image->height = 0;
  return true;
}

}  // namespace mfcalib::sim::detail
