// Binary little-endian PLY writer: vertex x y z, intensity, every field with its type, and an
// optional colour as uchar red green blue (what CloudCompare and MeshLab show).
#include <fstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "point_cloud/internal.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

namespace {

/// PLY has no 64-bit integers; values are held as double, so "double" keeps them exactly.
const char* plyTypeName(FieldType t) {
  switch (t) {
    case FieldType::kU8: return "uchar";
    case FieldType::kI8: return "char";
    case FieldType::kU16: return "ushort";
    case FieldType::kI16: return "short";
    case FieldType::kU32: return "uint";
    case FieldType::kI32: return "int";
    case FieldType::kF32: return "float";
    case FieldType::kF64:
    case FieldType::kU64:
    case FieldType::kI64: return "double";
  }
  return "double";
}

}  // namespace

void writePly(const fs::path& file, const PointCloud& cloud, const std::vector<std::array<std::uint8_t, 3>>& rgb) {
  std::vector<detail::OutColumn> cols = detail::outputColumns(file, cloud);
  const std::size_t n = cloud.size();
  for (detail::OutColumn& c : cols)
    if (c.type == FieldType::kU64 || c.type == FieldType::kI64) c.type = FieldType::kF64;
  if (!rgb.empty()) {
    if (rgb.size() != n)
      throw Error(file, "cannot write: " + std::to_string(rgb.size()) + " colours for " + std::to_string(n) + " points");
    static_assert(sizeof(std::array<std::uint8_t, 3>) == 3, "packed colours expected");
    const char* names[] = {"red", "green", "blue"};
    for (int k = 0; k < 3; ++k) {
      if (cloud.field(names[k])) throw Error(file, std::string("cannot write: the cloud has a field '") + names[k] +
                                                       "' and a colour was given too");
      detail::OutColumn c;
      c.name = names[k];
      c.type = FieldType::kU8;
      c.u8 = rgb.front().data() + k;
      c.stride = 3;
      cols.push_back(c);
    }
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by mfcalib\nelement vertex " +
                       std::to_string(n) + "\n";
  std::size_t step = 0;
  std::vector<std::size_t> offsets;
  for (const detail::OutColumn& c : cols) {
    header += std::string("property ") + plyTypeName(c.type) + " " + c.name + "\n";
    offsets.push_back(step);
    step += static_cast<std::size_t>(fieldTypeSize(c.type));
  }
  header += "end_header\n";
  writeFileAtomic(file, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(file, "cannot open for writing");
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    const std::size_t chunk = 1u << 16;
    std::vector<unsigned char> buf(chunk * step);
    for (std::size_t begin = 0; begin < n && out; begin += chunk) {
      const std::size_t m = std::min(chunk, n - begin);
      for (std::size_t c = 0; c < cols.size(); ++c) detail::scatterColumn(cols[c], begin, m, buf.data() + offsets[c], step);
      out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(m * step));
    }
    out.close();
    if (!out) throw Error(file, "write failed (disk full?)");
  });
}

}  // namespace mfcalib
