// PCD reader. The header is ours (pc_pcd_header.cpp); binary and binary_compressed bodies are read
// by PCL once the header and the file length are known to be consistent. ASCII bodies are parsed
// here: PCL's ASCII reader turns a malformed number into 0 without failing (a silent wrong answer)
// and is slow (one istringstream per value); ours rejects such files and uses from_chars.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cstring>
#include <fstream>
#include <mutex>

#include "mfcalib/core/error.hpp"
#include "pc_pcd.hpp"

namespace mfcalib::detail {

namespace {

const char* encodingName(PcdEncoding e) {
  switch (e) {
    case PcdEncoding::kAscii: return "ascii";
    case PcdEncoding::kBinary: return "binary";
    case PcdEncoding::kBinaryCompressed: return "binary_compressed";
  }
  return "?";
}

/// Byte offset of every column inside a packed point.
std::vector<std::size_t> columnOffsets(const PcdHeader& h) {
  std::vector<std::size_t> offsets;
  for (const PcdField& f : h.fields)
    for (std::size_t k = 0; k < f.count; ++k) offsets.push_back(f.offset + k * static_cast<std::size_t>(fieldTypeSize(f.type)));
  return offsets;
}

std::string printable(const char* p, const char* end) {
  std::string s;
  for (; p < end && s.size() < 24 && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n'; ++p)
    s += (*p >= 32 && *p < 127) ? *p : '?';
  return s;
}

PointCloud readAsciiBody(const fs::path& file, const PcdHeader& h) {
  const FileBytes bytes = readFileBytes(file);
  const std::vector<ColumnSpec> cols = h.columns();
  const char* p = bytes.data() + h.data_offset;
  const char* const end = bytes.data() + bytes.size();
  // Every value takes at least two characters: reject an absurd POINTS before allocating.
  if (static_cast<std::size_t>(end - p) / (2 * cols.size()) + 1 < h.points)
    throw Error(file, "truncated: POINTS is " + std::to_string(h.points) + " but the data has only " +
                          std::to_string(end - p) + " bytes");
  CloudBuilder b(file, cols, h.points);
  std::size_t line_no = 1;
  for (std::size_t k = 0; k < h.data_offset; ++k) line_no += bytes.data()[k] == '\n';
  std::size_t i = 0;
  auto isBlank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  for (; p < end; ++line_no) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!eol) eol = end;
    const std::string where = "line " + std::to_string(line_no) + ": ";
    while (p < eol && isBlank(*p)) ++p;
    if (p < eol) {
      if (i >= h.points)
        throw Error(file, where + "more data lines than POINTS " + std::to_string(h.points));
      for (std::size_t c = 0; c < cols.size(); ++c) {
        while (p < eol && isBlank(*p)) ++p;
        if (p == eol)
          throw Error(file, where + "point " + std::to_string(i) + " has " + std::to_string(c) +
                                " values, the header declares " + std::to_string(cols.size()));
        double v = 0.0;
        const char* start = p;
        if (!parseNumber(p, eol, v)) throw Error(file, where + "'" + printable(start, eol) + "' is not a number");
        if (!b.skipped(c) && !fieldValueFits(b.type(c), v))
          throw Error(file, where + "value '" + printable(start, eol) + "' of field '" + cols[c].name +
                                "' does not fit " + fieldTypeName(b.type(c)));
        b.set(c, i, v);
      }
      while (p < eol && isBlank(*p)) ++p;
      if (p != eol)
        throw Error(file, where + "point " + std::to_string(i) + " has more values than the " +
                              std::to_string(cols.size()) + " the header declares");
      ++i;
    }
    p = eol + (eol < end ? 1 : 0);
  }
  if (i != h.points)
    throw Error(file, "truncated: POINTS is " + std::to_string(h.points) + " but the file has " +
                          std::to_string(i) + " data lines");
  return b.take();
}

/// Checks that the body PCL is about to mmap is really there, and plausible.
void checkBinaryLength(const fs::path& file, const PcdHeader& h, std::size_t file_size) {
  const std::size_t available = file_size - h.data_offset;
  const std::size_t needed = h.points * h.point_step;
  if (h.encoding == PcdEncoding::kBinary) {
    if (available < needed)
      throw Error(file, "truncated: binary data needs " + std::to_string(needed) + " bytes after the header, the file has " +
                            std::to_string(available));
    return;
  }
  if (available < 8) throw Error(file, "truncated: binary_compressed data has no block sizes");
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  std::uint32_t sizes[2] = {0, 0};
  in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
  if (!in) throw Error(file, "cannot read the binary_compressed block sizes");
  const std::size_t compressed = sizes[0], uncompressed = sizes[1];
  if (uncompressed != needed)
    throw Error(file, "binary_compressed block says " + std::to_string(uncompressed) +
                          " uncompressed bytes, the header implies " + std::to_string(needed));
  if (compressed == 0) throw Error(file, "binary_compressed block is empty");
  if (compressed > available - 8)
    throw Error(file, "truncated: compressed block of " + std::to_string(compressed) + " bytes, only " +
                          std::to_string(available - 8) + " bytes follow the header");
  // LZF expands at most 264 bytes from a 3-byte back-reference: a larger ratio is corruption.
  if (uncompressed > 90 * compressed + 64)
    throw Error(file, "binary_compressed block sizes are implausible (" + std::to_string(compressed) + " -> " +
                          std::to_string(uncompressed) + " bytes)");
}

PointCloud readBinaryBodyWithPcl(const fs::path& file, const PcdHeader& h) {
  // Libraries never print; PCL would report problems on the console instead of to us.
  static std::once_flag quiet;
  std::call_once(quiet, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = -1;
  try {
    rc = reader.read(file.string(), blob, origin, orientation, version, 0);
  } catch (const std::exception& e) {
    throw Error(file, std::string("PCL failed to read the data: ") + e.what());
  }
  if (rc != 0)
    throw Error(file, h.encoding == PcdEncoding::kBinaryCompressed
                          ? "the compressed data is corrupt (PCL could not decompress it)"
                          : "PCL could not read the binary data");
  if (blob.point_step != h.point_step || blob.data.size() != h.points * h.point_step ||
      static_cast<std::size_t>(blob.width) * blob.height != h.points)
    throw Error(file, "PCL read a different layout than the header declares");
  CloudBuilder b(file, h.columns(), h.points);
  const std::vector<std::size_t> offsets = columnOffsets(h);
  for (std::size_t c = 0; c < b.columns(); ++c) b.gather(c, blob.data.data() + offsets[c], h.point_step, false);
  return b.take();
}

}  // namespace

PointCloud readPcd(const fs::path& file, PointCloudReadReport* report) {
  const std::size_t file_size = fileSizeChecked(file);
  const PcdHeader h = parsePcdHeader(file, readFileBytes(file, 1u << 16).view());
  const std::string format = std::string("pcd ") + encodingName(h.encoding);
  PointCloud cloud;
  if (h.points == 0) {
    cloud = CloudBuilder(file, h.columns(), 0).take();
  } else if (h.encoding == PcdEncoding::kAscii) {
    cloud = readAsciiBody(file, h);
  } else {
    checkBinaryLength(file, h, file_size);
    cloud = readBinaryBodyWithPcl(file, h);
  }
  return finishRead(std::move(cloud), format, h.points, h.fieldNames(), report);
}

}  // namespace mfcalib::detail
