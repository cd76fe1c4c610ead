// The untrusted bytes of a glTF scene, before tinygltf parses them: only a regular file of bounded
// size is read, a GLB's framing is checked, the JSON's nesting is bounded (tinygltf converts it to
// its Value tree recursively: extras nested 100,000 deep overflowed the stack), and every external
// file it asks for must lie inside the scene's folder and be a regular file (a buffer URI
// "../../../../etc/passwd" was read). tinygltf's own path expansion (wordexp) is never used.
#include <tiny_gltf.h>

#include <cstdio>
#include <cstring>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "scene/internal.hpp"

namespace mfcalib::sim::detail {
namespace {

namespace fs = std::filesystem;

std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]);
}

// The JSON chunk of a GLB (glTF 2.0, section 4.4): 12-byte header, then chunk 0 of type JSON.
std::string_view glbJsonChunk(const fs::path& file, const std::string& bytes) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 20) throw Error(file, "not a GLB file: shorter than its 20-byte header");
  if (std::memcmp(b, "glTF", 4) != 0) throw Error(file, "not a GLB file (no 'glTF' magic)");
  if (le32(b + 4) != 2) throw Error(file, "GLB version " + std::to_string(le32(b + 4)) + " (only glTF 2.0 is read)");
  const std::uint64_t declared = le32(b + 8), chunk = le32(b + 12);
  if (declared > bytes.size())
    throw Error(file, "GLB header says " + std::to_string(declared) + " bytes, the file has " +
                          std::to_string(bytes.size()));
  if (le32(b + 16) != 0x4E4F534Au) throw Error(file, "GLB: the first chunk is not JSON");
  if (chunk > declared - 20) throw Error(file, "GLB: the JSON chunk runs past the end of the file");
  return std::string_view(bytes.data() + 20, static_cast<std::size_t>(chunk));
}

bool insideFolder(const fs::path& folder, const fs::path& p) {
  const fs::path rel = p.lexically_relative(folder);
  return !rel.empty() && *rel.begin() != ".." && rel.is_relative();
}

// tinygltf asks FileExists for every candidate path (the scene's folder, then the current folder),
// then ReadWholeFile for the one found. Both refuse what lies outside the scene's folder.
bool confinedFileExists(const std::string& abs_filename, void* user) {
  auto* src = static_cast<GltfSource*>(user);
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::path(abs_filename), ec);
  if (ec) return false;
  if (!insideFolder(src->folder, p)) {
    // Said only for the candidate under the scene's folder (the URI itself leaves it through ".."
    // or a link); tinygltf's second candidate, under the current folder, is refused silently.
    const std::string base = src->folder.string() + "/";
    if (abs_filename.compare(0, base.size(), base) == 0)
      src->refusals.push_back("'" + abs_filename.substr(base.size()) + "' leads outside the scene's folder " +
                              src->folder.string() + " (external buffers and images must lie inside it)");
    return false;
  }
  // Anything that exists: ReadWholeFile then refuses a FIFO or a device by name.
  return fs::exists(p, ec);
}

std::string identityPath(const std::string& path, void*) { return path; }

bool confinedReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* src = static_cast<GltfSource*>(user);
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::path(path), ec);
  if (ec || !insideFolder(src->folder, p)) {
    *err = "outside the scene's folder";
    return false;
  }
  try {
    const std::size_t left = kMaxSceneBytes > src->external_bytes ? kMaxSceneBytes - src->external_bytes : 0;
    const std::string bytes = readBoundedText(p, "a glTF buffer or image", left);
    src->external_bytes += bytes.size();
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const Error& e) {
    src->refusals.push_back(e.what());
    *err = e.what();
    return false;
  }
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  *err = "the loader writes nothing";
  return false;
}

}  // namespace

void readGltfSource(const fs::path& file, bool binary, GltfSource* src) {
  src->file = file;
  src->binary = binary;
  src->bytes = readBoundedText(file, "a glTF scene", kMaxSceneBytes);
  std::error_code ec;
  src->folder = fs::canonical(fs::absolute(file, ec).parent_path(), ec);
  if (ec) throw Error(file, "cannot resolve the scene's folder: " + ec.message());
  const std::string_view json = binary ? glbJsonChunk(file, src->bytes) : std::string_view(src->bytes);
  if (jsonNestingDepth(json, kMaxGltfJsonDepth) > kMaxGltfJsonDepth)
    throw Error(file, "glTF JSON nested deeper than " + std::to_string(kMaxGltfJsonDepth) +
                          " levels (a scene needs about 8; deep extras are refused)");
}

tinygltf::FsCallbacks confinedFsCallbacks(GltfSource* src) {
  tinygltf::FsCallbacks fs{};
  fs.FileExists = &confinedFileExists;
  fs.ExpandFilePath = &identityPath;
  fs.ReadWholeFile = &confinedReadWholeFile;
  fs.WriteWholeFile = &refuseWrite;
  fs.user_data = src;
  return fs;
}

std::string beyondCoordinateRange(double distance_m) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.3g m from the origin (at most %.0f m on each axis)", distance_m, kMaxCoordinateM);
  return buf;
}

bool textureDimensions(const unsigned char* b, std::size_t size, int* width, int* height) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size >= 24 && std::memcmp(b, kPng, 8) == 0 && std::memcmp(b + 12, "IHDR", 4) == 0) {
    const std::uint32_t w = be32(b + 16), h = be32(b + 20);
    if (w > 0x7FFFFFFFu || h > 0x7FFFFFFFu) return false;
    *width = static_cast<int>(w);
    *height = static_cast<int>(h);
    return true;
  }
  // JPEG: markers up to a start-of-frame (SOF0-SOF15 but DHT C4, JPG C8, DAC CC), which holds the size.
  if (size < 4 || b[0] != 0xFF || b[1] != 0xD8) return false;
  std::size_t pos = 2;
  while (pos + 4 <= size) {
    if (b[pos] != 0xFF) return false;
    const unsigned char marker = b[pos + 1];
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    const std::size_t length = (std::size_t(b[pos + 2]) << 8) | b[pos + 3];
    if (length < 2) return false;
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (pos + 9 > size) return false;
      *height = (int(b[pos + 5]) << 8) | b[pos + 6];
      *width = (int(b[pos + 7]) << 8) | b[pos + 8];
      return true;
    }
    pos += 2 + length;
  }
  return false;
}

}  // namespace mfcalib::sim::detail
