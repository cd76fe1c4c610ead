// Binary little-endian PLY writer: vertex x y z, intensity, every field with its type, and an
// optional colour as uchar red green blue (what CloudCompare and MeshLab show).
#include <fstream>
#include <functional>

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

/// The columns of `cloud` as written (no 64-bit integers), then the colour's, from `rgb` (may be null).
std::vector<detail::OutColumn> plyColumns(const fs::path& file, const PointCloud& cloud, const std::uint8_t* rgb) {
  std::vector<detail::OutColumn> cols = detail::outputColumns(file, cloud);
  for (detail::OutColumn& c : cols)
    if (c.type == FieldType::kU64 || c.type == FieldType::kI64) c.type = FieldType::kF64;
  if (rgb) {
    const char* names[] = {"red", "green", "blue"};
    for (int k = 0; k < 3; ++k) {
      if (cloud.field(names[k])) throw Error(file, std::string("cannot write: the cloud has a field '") + names[k] +
                                                       "' and a colour was given too");
      detail::OutColumn c;
      c.name = names[k];
      c.type = FieldType::kU8;
      c.u8 = rgb + k;
      c.stride = 3;
      cols.push_back(c);
    }
  }
  return cols;
}

/// Writes n points: `columns(begin, m)` gives the columns whose points [at, at + m) are points
/// [begin, begin + m) of the file.
void writePlyColumns(const fs::path& file, std::size_t n, const std::vector<detail::OutColumn>& layout,
                     const std::function<std::vector<detail::OutColumn>(std::size_t begin, std::size_t m, std::size_t* at)>& columns) {
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by mfcalib\nelement vertex " +
                       std::to_string(n) + "\n";
  std::size_t step = 0;
  std::vector<std::size_t> offsets;
  for (const detail::OutColumn& c : layout) {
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
      std::size_t at = 0;
      const std::vector<detail::OutColumn> cols = columns(begin, m, &at);
      for (std::size_t c = 0; c < cols.size(); ++c) detail::scatterColumn(cols[c], at, m, buf.data() + offsets[c], step);
      out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(m * step));
    }
    out.close();
    if (!out) throw Error(file, "write failed (disk full?)");
  });
}

void checkColours(const fs::path& file, std::size_t colours, std::size_t n) {
  static_assert(sizeof(std::array<std::uint8_t, 3>) == 3, "packed colours expected");
  if (colours != 0 && colours != n)
    throw Error(file, "cannot write: " + std::to_string(colours) + " colours for " + std::to_string(n) + " points");
}

}  // namespace

void writePly(const fs::path& file, const PointCloud& cloud, const std::vector<std::array<std::uint8_t, 3>>& rgb) {
  checkColours(file, rgb.size(), cloud.size());
  const std::vector<detail::OutColumn> cols = plyColumns(file, cloud, rgb.empty() ? nullptr : rgb.front().data());
  writePlyColumns(file, cloud.size(), cols, [&](std::size_t begin, std::size_t, std::size_t* at) {
    *at = begin;
    return cols;
  });
}

namespace {

template <class Row>
void writeRows(const fs::path& file, const PointCloud& cloud, const std::vector<Row>& rows,
               const std::vector<std::array<std::uint8_t, 3>>& rgb) {
  checkColours(file, rgb.size(), rows.size());
  for (const Row r : rows)
    if (r >= cloud.size()) throw Error(file, "cannot write: row " + std::to_string(r) + " of a cloud of " + std::to_string(cloud.size()));
  const std::uint8_t* colours = rgb.empty() ? nullptr : rgb.front().data();
  const std::vector<detail::OutColumn> layout = plyColumns(file, cloud, colours);
  PointCloud part;
  writePlyColumns(file, rows.size(), layout, [&](std::size_t begin, std::size_t m, std::size_t* at) {
    const auto first = rows.begin() + static_cast<std::ptrdiff_t>(begin);
    part = cloud.select(std::vector<std::size_t>(first, first + static_cast<std::ptrdiff_t>(m)));
    *at = 0;
    return plyColumns(file, part, colours ? colours + 3 * begin : nullptr);
  });
}

}  // namespace

void writePlyRows(const fs::path& file, const PointCloud& cloud, const std::vector<std::size_t>& rows,
                  const std::vector<std::array<std::uint8_t, 3>>& rgb) {
  writeRows(file, cloud, rows, rgb);
}

void writePlyRows(const fs::path& file, const PointCloud& cloud, const std::vector<std::uint32_t>& rows,
                  const std::vector<std::array<std::uint8_t, 3>>& rgb) {
  writeRows(file, cloud, rows, rgb);
}

}  // namespace mfcalib
