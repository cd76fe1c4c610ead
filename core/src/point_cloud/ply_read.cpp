// PLY reader (ascii, binary_little_endian, binary_big_endian). The vertex element gives the
// points; elements before it (faces, edges, ...) are skipped item by item, their list properties
// included; elements after it are not needed and not read.
#include <cmath>
#include <sstream>

#include "mfcalib/core/error.hpp"
#include "point_cloud/internal.hpp"

namespace mfcalib::detail {

namespace {

enum class PlyFormat { kAscii, kLittle, kBig };

struct PlyProperty {
  std::string name;
  FieldType type = FieldType::kF32;
  bool list = false;
  FieldType count_type = FieldType::kU8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body = 0;  ///< first byte after end_header
};

bool plyType(const std::string& s, FieldType& t) {
  static const std::pair<const char*, FieldType> kNames[] = {
      {"char", FieldType::kI8},     {"int8", FieldType::kI8},      {"uchar", FieldType::kU8},
      {"uint8", FieldType::kU8},    {"short", FieldType::kI16},    {"int16", FieldType::kI16},
      {"ushort", FieldType::kU16},  {"uint16", FieldType::kU16},   {"int", FieldType::kI32},
      {"int32", FieldType::kI32},   {"uint", FieldType::kU32},     {"uint32", FieldType::kU32},
      {"float", FieldType::kF32},   {"float32", FieldType::kF32},  {"double", FieldType::kF64},
      {"float64", FieldType::kF64}, {"int64", FieldType::kI64},    {"uint64", FieldType::kU64}};
  for (const auto& [name, type] : kNames)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

PlyHeader parseHeader(const fs::path& file, std::string_view bytes) {
  auto fail = [&](const std::string& what) { throw Error(file, "PLY header: " + what); };
  PlyHeader h;
  bool have_format = false, have_end = false;
  std::size_t pos = 0, line_no = 0;
  while (pos < bytes.size() && !have_end) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line(bytes.substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream in(line);
    std::string key;
    in >> key;
    const std::string where = " (line " + std::to_string(line_no) + ")";
    if (line_no == 1) {
      if (key != "ply") fail("the file does not start with 'ply'");
      continue;
    }
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string kind, version;
      in >> kind >> version;
      if (kind == "ascii") h.format = PlyFormat::kAscii;
      else if (kind == "binary_little_endian") h.format = PlyFormat::kLittle;
      else if (kind == "binary_big_endian") h.format = PlyFormat::kBig;
      else fail("unknown format '" + kind + "'" + where);
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      long long count = -1;
      if (!(in >> e.name >> count) || count < 0) fail("element needs a name and a count" + where);
      e.count = static_cast<std::size_t>(count);
      h.elements.push_back(e);
    } else if (key == "property") {
      if (h.elements.empty()) fail("property before any element" + where);
      PlyProperty p;
      std::string type;
      in >> type;
      if (type == "list") {
        std::string count_type, item_type;
        in >> count_type >> item_type >> p.name;
        p.list = true;
        if (!plyType(count_type, p.count_type) || !fieldTypeIsInteger(p.count_type) || !plyType(item_type, p.type))
          fail("bad list property types '" + count_type + " " + item_type + "'" + where);
      } else {
        in >> p.name;
        if (!plyType(type, p.type)) fail("unknown property type '" + type + "'" + where);
      }
      if (p.name.empty()) fail("property without a name" + where);
      h.elements.back().props.push_back(p);
    } else if (key == "end_header") {
      have_end = true;
    } else {
      fail("unknown line '" + line.substr(0, 40) + "'" + where);
    }
  }
  if (!have_end) fail("no end_header line");
  if (!have_format) fail("no format line");
  h.body = pos;
  return h;
}

std::vector<ColumnSpec> vertexColumns(const PlyElement& v) {
  std::vector<ColumnSpec> cols;
  for (const PlyProperty& p : v.props) cols.push_back({p.list ? std::string() : p.name, p.type, ""});
  return cols;
}

/// Binary body: skip the elements before the vertex element, then read it.
PointCloud readBinary(const fs::path& file, const FileBytes& bytes, const PlyHeader& h, std::size_t vi,
                      const PointCloudReadOptions& options) {
  const bool swap = h.format == PlyFormat::kBig;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t end = bytes.size();
  std::size_t pos = h.body;
  auto truncated = [&](const PlyElement& e, std::size_t item) {
    throw Error(file, "truncated: the body ends inside " + e.name + " " + std::to_string(item) + " of " +
                          std::to_string(e.count));
  };
  // Walks one item with list properties; calls take(prop, ptr) for every scalar.
  auto walkItem = [&](const PlyElement& e, std::size_t item, auto&& take) {
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      const PlyProperty& p = e.props[k];
      const std::size_t size = static_cast<std::size_t>(fieldTypeSize(p.type));
      if (!p.list) {
        if (end - pos < size) truncated(e, item);
        take(k, data + pos);
        pos += size;
        continue;
      }
      const std::size_t csize = static_cast<std::size_t>(fieldTypeSize(p.count_type));
      if (end - pos < csize) truncated(e, item);
      const double n = loadScalar(p.count_type, data + pos, swap);
      pos += csize;
      if (n < 0) throw Error(file, e.name + " " + std::to_string(item) + ": negative list length");
      if (static_cast<double>(end - pos) < n * static_cast<double>(size)) truncated(e, item);
      pos += static_cast<std::size_t>(n) * size;
    }
  };
  for (std::size_t ei = 0; ei < vi; ++ei) {
    const PlyElement& e = h.elements[ei];
    if (e.props.empty()) continue;  // items of no bytes: nothing to skip (and no endless loop)
    for (std::size_t item = 0; item < e.count; ++item) walkItem(e, item, [](std::size_t, const unsigned char*) {});
  }
  const PlyElement& v = h.elements[vi];
  bool has_list = false;
  std::size_t stride = 0, min_stride = 0;
  std::vector<std::size_t> offsets;
  for (const PlyProperty& p : v.props) {
    has_list = has_list || p.list;
    offsets.push_back(stride);
    stride += static_cast<std::size_t>(fieldTypeSize(p.type));
    min_stride += static_cast<std::size_t>(fieldTypeSize(p.list ? p.count_type : p.type));
  }
  // Before allocating: the header's vertex count must fit in what is left of the file.
  if (min_stride > 0 && (end - pos) / min_stride < v.count)
    throw Error(file, "truncated: " + std::to_string(v.count) + " vertices need at least " +
                          std::to_string(v.count * min_stride) + " bytes, the file has " + std::to_string(end - pos));
  CloudBuilder b(file, vertexColumns(v), v.count, options);
  if (!has_list) {  // fixed-size records: column by column
    for (std::size_t c = 0; c < v.props.size(); ++c)
      if (!b.skipped(c)) b.gather(c, data + pos + offsets[c], stride, swap);
    return b.take();
  }
  for (std::size_t item = 0; item < v.count; ++item)
    walkItem(v, item, [&](std::size_t k, const unsigned char* p) { b.set(k, item, loadScalar(v.props[k].type, p, swap)); });
  return b.take();
}

PointCloud readAscii(const fs::path& file, const FileBytes& bytes, const PlyHeader& h, std::size_t vi,
                     const PointCloudReadOptions& options) {
  const char* p = bytes.data() + h.body;
  const char* const end = bytes.data() + bytes.size();
  auto next = [&](const PlyElement& e, std::size_t item) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
    if (p == end)
      throw Error(file, "truncated: the body ends inside " + e.name + " " + std::to_string(item) + " of " +
                            std::to_string(e.count));
    double v = 0.0;
    const char* start = p;
    if (!parseNumber(p, end, v)) {
      std::string token;
      for (const char* q = start; q < end && token.size() < 24 && static_cast<unsigned char>(*q) > ' '; ++q)
        token += *q < 127 ? *q : '?';
      throw Error(file, e.name + " " + std::to_string(item) + ": '" + token + "' is not a number");
    }
    return v;
  };
  // A list length, checked before it is used as a loop count.
  auto listLength = [&](const PlyElement& e, std::size_t item) {
    const double n = next(e, item);
    if (!(n >= 0) || n != std::floor(n) || n > static_cast<double>(end - p))
      throw Error(file, e.name + " " + std::to_string(item) + ": bad list length");
    return static_cast<std::size_t>(n);
  };
  auto skipItem = [&](const PlyElement& e, std::size_t item) {
    for (const PlyProperty& prop : e.props) {
      const std::size_t n = prop.list ? listLength(e, item) : 1;
      for (std::size_t k = 0; k < n; ++k) next(e, item);
    }
  };
  for (std::size_t ei = 0; ei < vi; ++ei) {
    if (h.elements[ei].props.empty()) continue;
    for (std::size_t item = 0; item < h.elements[ei].count; ++item) skipItem(h.elements[ei], item);
  }
  const PlyElement& v = h.elements[vi];
  // Every value takes at least two characters (a digit and a separator): reject absurd counts
  // before allocating.
  if (!v.props.empty() && static_cast<std::size_t>(end - p) / (2 * v.props.size()) + 1 < v.count)
    throw Error(file, "truncated: the body is too short for " + std::to_string(v.count) + " vertices");
  CloudBuilder b(file, vertexColumns(v), v.count, options);
  for (std::size_t item = 0; item < v.count; ++item) {
    for (std::size_t k = 0; k < v.props.size(); ++k) {
      const PlyProperty& prop = v.props[k];
      if (prop.list) {
        const std::size_t n = listLength(v, item);
        for (std::size_t j = 0; j < n; ++j) next(v, item);
        continue;
      }
      const double value = next(v, item);
      if (!fieldValueFits(prop.type, value))
        throw Error(file, "vertex " + std::to_string(item) + ": value of '" + prop.name + "' does not fit " +
                              fieldTypeName(prop.type));
      b.set(k, item, value);
    }
  }
  return b.take();
}

}  // namespace

PointCloud readPly(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report) {
  const FileBytes bytes = readFileBytes(file);
  const PlyHeader h = parseHeader(file, bytes.view());
  std::size_t vi = h.elements.size();
  for (std::size_t k = 0; k < h.elements.size(); ++k)
    if (h.elements[k].name == "vertex") vi = k;
  if (vi == h.elements.size()) throw Error(file, "PLY header: no vertex element");
  std::vector<std::string> names;
  for (const PlyProperty& p : h.elements[vi].props) names.push_back(p.name);
  const char* kinds[] = {"ply ascii", "ply binary_little_endian", "ply binary_big_endian"};
  PointCloud cloud = h.format == PlyFormat::kAscii ? readAscii(file, bytes, h, vi, options)
                                                    : readBinary(file, bytes, h, vi, options);
  return finishRead(std::move(cloud), kinds[static_cast<int>(h.format)], h.elements[vi].count, names, report);
}

}  // namespace mfcalib::detail
