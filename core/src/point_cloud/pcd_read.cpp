// PCD reader. The header is ours (pcd_header.cpp), and so are the bodies: binary and
// binary_compressed in pcd_binary.cpp, ASCII here. PCL's ASCII reader turns a malformed number
// into 0 without failing (a silent wrong answer) and is slow (one istringstream per value); ours
// rejects such files and uses from_chars.
#include <cstring>

#include "mfcalib/core/error.hpp"
#include "point_cloud/pcd.hpp"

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

std::string printable(const char* p, const char* end) {
  std::string s;
  for (; p < end && s.size() < 24 && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n'; ++p)
    s += (*p >= 32 && *p < 127) ? *p : '?';
  return s;
}

PointCloud readAsciiBody(const fs::path& file, const PcdHeader& h, const PointCloudReadOptions& options) {
  const FileBytes bytes = readFileBytes(file);
  const std::vector<ColumnSpec> cols = h.columns();
  const char* p = bytes.data() + h.data_offset;
  const char* const end = bytes.data() + bytes.size();
  // Every value takes at least two characters: reject an absurd POINTS before allocating.
  if (static_cast<std::size_t>(end - p) / (2 * cols.size()) + 1 < h.points)
    throw Error(file, "truncated: POINTS is " + std::to_string(h.points) + " but the data has only " +
                          std::to_string(end - p) + " bytes");
  CloudBuilder b(file, cols, h.points, options);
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

}  // namespace

PointCloud readPcd(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report) {
  const std::size_t file_size = fileSizeChecked(file);
  const PcdHeader h = parsePcdHeader(file, readFileBytes(file, kMaxPcdHeaderBytes).view());
  const std::string format = std::string("pcd ") + encodingName(h.encoding);
  PointCloud cloud;
  if (h.points == 0) {
    cloud = CloudBuilder(file, h.columns(), 0, options).take();
  } else if (h.encoding == PcdEncoding::kAscii) {
    cloud = readAsciiBody(file, h, options);
  } else {
    cloud = readPcdBinaryBody(file, h, file_size, options);
  }
  return finishRead(std::move(cloud), format, h.points, h.fieldNames(), report);
}

}  // namespace mfcalib::detail
