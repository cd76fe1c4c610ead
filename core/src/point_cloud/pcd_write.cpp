// PCD writer: ascii, binary and binary_compressed, every field with its declared type.
// Points are packed in chunks straight from the cloud's arrays (no per-point stream calls), so a
// 7 M point cloud is written in about the time the disk needs.
#include <fstream>
#include <limits>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "point_cloud/pcd.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

std::string detail::pcdHeaderText(const std::vector<std::pair<std::string, FieldType>>& fields, std::size_t n,
                                  const char* data) {
  std::string names, sizes, types, counts;
  for (const auto& [name, type] : fields) {
    names += " " + name;
    sizes += " " + std::to_string(fieldTypeSize(type));
    types += std::string(" ") + detail::pcdTypeLetter(type);
    counts += " 1";
  }
  const std::string npts = std::to_string(n);
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes +
         "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + npts + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         npts + "\nDATA " + data + "\n";
}

namespace {

using detail::OutColumn;

std::string pcdHeader(const std::vector<OutColumn>& cols, std::size_t n, const char* data) {
  std::vector<std::pair<std::string, FieldType>> fields;
  for (const OutColumn& c : cols) fields.emplace_back(c.name, c.type);
  return detail::pcdHeaderText(fields, n, data);
}

void writeOrThrow(std::ofstream& out, const fs::path& file, const void* data, std::size_t size) {
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw Error(file, "write failed (disk full?)");
}

void writeAscii(std::ofstream& out, const fs::path& file, const std::vector<OutColumn>& cols, std::size_t n) {
  std::string text;
  text.reserve(1 << 20);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c) text += ' ';
      detail::appendValue(text, cols[c], i);
    }
    text += '\n';
    if (text.size() > (1u << 20) - 512) {
      writeOrThrow(out, file, text.data(), text.size());
      text.clear();
    }
  }
  writeOrThrow(out, file, text.data(), text.size());
}

void writeBinary(std::ofstream& out, const fs::path& file, const std::vector<OutColumn>& cols, std::size_t n) {
  std::size_t step = 0;
  std::vector<std::size_t> offsets;
  for (const OutColumn& c : cols) {
    offsets.push_back(step);
    step += static_cast<std::size_t>(fieldTypeSize(c.type));
  }
  const std::size_t chunk = 1u << 16;
  std::vector<unsigned char> buf(chunk * step);
  for (std::size_t begin = 0; begin < n; begin += chunk) {
    const std::size_t m = std::min(chunk, n - begin);
    for (std::size_t c = 0; c < cols.size(); ++c) detail::scatterColumn(cols[c], begin, m, buf.data() + offsets[c], step);
    writeOrThrow(out, file, buf.data(), m * step);
  }
}

// binary_compressed: the columns one after the other (all x, then all y, ...), LZF-compressed,
// preceded by the compressed and uncompressed sizes as uint32.
void writeCompressed(std::ofstream& out, const fs::path& file, const std::vector<OutColumn>& cols, std::size_t n) {
  std::size_t step = 0;
  for (const OutColumn& c : cols) step += static_cast<std::size_t>(fieldTypeSize(c.type));
  const std::size_t raw_size = n * step;
  if (raw_size > std::numeric_limits<std::uint32_t>::max() / 2)
    throw Error(file, "cloud too large for binary_compressed PCD (use binary)");
  std::vector<unsigned char> raw(raw_size);
  std::size_t base = 0;
  for (const OutColumn& c : cols) {
    const std::size_t size = static_cast<std::size_t>(fieldTypeSize(c.type));
    detail::scatterColumn(c, 0, n, raw.data() + base, size);
    base += n * size;
  }
  // LZF grows incompressible data by at most one byte per 32, so the size fits in uint32 too.
  const std::vector<unsigned char> packed = detail::lzfCompress(raw.data(), raw_size);
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(packed.size()), static_cast<std::uint32_t>(raw_size)};
  writeOrThrow(out, file, sizes, sizeof(sizes));
  writeOrThrow(out, file, packed.data(), packed.size());
}

}  // namespace

void writePcd(const fs::path& file, const PointCloud& cloud, PcdEncoding encoding) {
  const std::vector<OutColumn> cols = detail::outputColumns(file, cloud);
  const std::size_t n = cloud.size();
  const char* data = encoding == PcdEncoding::kAscii    ? "ascii"
                     : encoding == PcdEncoding::kBinary ? "binary"
                                                        : "binary_compressed";
  writeFileAtomic(file, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(file, "cannot open for writing");
    const std::string header = pcdHeader(cols, n, data);
    writeOrThrow(out, file, header.data(), header.size());
    if (encoding == PcdEncoding::kAscii) writeAscii(out, file, cols, n);
    else if (encoding == PcdEncoding::kBinary) writeBinary(out, file, cols, n);
    else writeCompressed(out, file, cols, n);
    out.close();
    if (!out) throw Error(file, "write failed (disk full?)");
  });
}

}  // namespace mfcalib
