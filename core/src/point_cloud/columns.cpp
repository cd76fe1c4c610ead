// Typed columns of packed records and the builder shared by the PCD, PLY and KITTI readers.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <charconv>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <system_error>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/huge_pages.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "point_cloud/internal.hpp"

namespace mfcalib::detail {

namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the point cloud readers assume a little-endian host");

template <class T>
inline T loadRaw(const unsigned char* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
    return v;
  }
  unsigned char b[sizeof(T)];
  for (std::size_t k = 0; k < sizeof(T); ++k) b[k] = p[sizeof(T) - 1 - k];
  std::memcpy(&v, b, sizeof(T));
  return v;
}

/// Calls f(T{}) with the C++ type stored for `t`: one switch per column, not per value.
template <class F>
void withType(FieldType t, F&& f) {
  switch (t) {
    case FieldType::kU8: f(std::uint8_t{}); break;
    case FieldType::kU16: f(std::uint16_t{}); break;
    case FieldType::kU32: f(std::uint32_t{}); break;
    case FieldType::kU64: f(std::uint64_t{}); break;
    case FieldType::kI8: f(std::int8_t{}); break;
    case FieldType::kI16: f(std::int16_t{}); break;
    case FieldType::kI32: f(std::int32_t{}); break;
    case FieldType::kI64: f(std::int64_t{}); break;
    case FieldType::kF32: f(float{}); break;
    case FieldType::kF64: f(double{}); break;
  }
}

template <class T, class Out>
void gatherTyped(const unsigned char* src, std::size_t stride, std::size_t n, Out* dst,
                 std::size_t dst_stride, bool swap) {
  if (swap) {
    for (std::size_t i = 0; i < n; ++i) dst[i * dst_stride] = static_cast<Out>(loadRaw<T>(src + i * stride, true));
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, src + i * stride, sizeof(T));
      dst[i * dst_stride] = static_cast<Out>(v);
    }
  }
}

}  // namespace

std::size_t fileSizeChecked(const fs::path& file) {
  // Only regular files: a FIFO would hang the reader, /dev/zero would be read without end.
  const std::uintmax_t size = regularFileSize(file, "a point cloud file");
  if (size == 0) throw Error(file, "file is empty");
  return static_cast<std::size_t>(size);
}

FileBytes readFileBytes(const fs::path& file, std::size_t max_bytes) {
  const std::size_t size = std::min(fileSizeChecked(file), max_bytes);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file, "cannot open for reading");
  std::unique_ptr<char[]> buf(new char[size]);  // deliberately not value-initialised
  in.read(buf.get(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) throw Error(file, "read failed");
  return FileBytes(std::move(buf), size);
}

ContentKind sniffContent(std::string_view head) {
  if (head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0) return ContentKind::kPly;
  // A PCD file opens with optional '#' comments, then VERSION or FIELDS (COLUMNS in old files).
  std::size_t pos = 0;
  for (int line = 0; line < 8 && pos < head.size() && pos < 4096; ++line) {
    const std::size_t eol = head.find('\n', pos);
    const std::string text(head.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos));
    pos = eol == std::string::npos ? head.size() : eol + 1;
    const std::size_t start = text.find_first_not_of(" \t\r");
    if (start == std::string::npos) continue;
    if (text[start] == '#') {
      if (text.find(".PCD") != std::string::npos) return ContentKind::kPcd;
      continue;
    }
    for (const char* key : {"VERSION", "FIELDS", "COLUMNS"})
      if (text.compare(start, std::strlen(key), key) == 0) return ContentKind::kPcd;
    break;
  }
  return ContentKind::kOther;
}

const char* contentKindName(ContentKind k) {
  switch (k) {
    case ContentKind::kPcd: return "PCD";
    case ContentKind::kPly: return "PLY";
    case ContentKind::kOther: break;
  }
  return "unknown";
}

int intensityRank(const std::string& raw) {
  // Case-insensitive: CloudCompare writes "scalar_Intensity".
  std::string name = raw;
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (name == "intensity") return 0;
  if (name == "reflectivity") return 1;
  if (name == "scalar_intensity") return 2;
  if (name == "i") return 3;
  return -1;
}

CloudBuilder::CloudBuilder(const fs::path& file, const std::vector<ColumnSpec>& columns, std::size_t n,
                           const PointCloudReadOptions& options, bool sized) {
  auto wanted = [&](const ColumnSpec& col) {
    if (!options.fields) return true;
    for (const std::string& f : *options.fields)
      if (f == col.name || (!col.group.empty() && f == col.group)) return true;
    return false;
  };
  targets_.resize(columns.size());
  std::set<std::string> seen;
  int best_rank = 1000;
  std::size_t intensity_column = columns.size();
  bool has[3] = {false, false, false};
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const ColumnSpec& col = columns[c];
    targets_[c].type = col.type;
    if (col.name.empty() || col.name == "_") continue;
    if (!seen.insert(col.name).second) throw Error(file, "field '" + col.name + "' appears twice");
    if (col.name.size() == 1 && col.name[0] >= 'x' && col.name[0] <= 'z') {
      const int axis = col.name[0] - 'x';
      targets_[c].kind = axis == 0 ? Kind::kX : axis == 1 ? Kind::kY : Kind::kZ;
      has[axis] = true;
      continue;
    }
    // The intensity channel is chosen among all columns, so that a subset picks the same one.
    const int rank = intensityRank(col.name);
    if (rank >= 0 && rank < best_rank) {
      best_rank = rank;
      intensity_column = c;
    }
    if (wanted(col)) targets_[c].kind = Kind::kField;  // the intensity column is re-labelled below
  }
  for (int axis = 0; axis < 3; ++axis)
    if (!has[axis]) throw Error(file, std::string("no field '") + char('x' + axis) + "' (x, y and z are required)");
  if (intensity_column < columns.size()) {
    const bool keep = targets_[intensity_column].kind == Kind::kField ||
                      wanted(ColumnSpec{"intensity", FieldType::kF32, ""});
    targets_[intensity_column].kind = keep ? Kind::kIntensity : Kind::kSkip;
    if (!keep) intensity_column = columns.size();
  }

  const std::size_t now = sized ? n : 0;
  cloud_.points.reserve(n);
  adviseHugePages(cloud_.points);
  cloud_.points.resize(now, Eigen::Vector3f::Zero());
  intensity_ = intensity_column < columns.size();
  if (intensity_) {
    cloud_.intensity.reserve(n);
    adviseHugePages(cloud_.intensity);
    cloud_.intensity.resize(now, 0.0f);
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (targets_[c].kind != Kind::kField) continue;
    targets_[c].field = cloud_.fields.size();
    PointField f;
    f.name = columns[c].name;
    f.type = columns[c].type;
    f.values.reserve(n);
    adviseHugePages(f.values);
    f.values.resize(now, 0.0);
    cloud_.fields.push_back(std::move(f));
  }
}

void CloudBuilder::gatherInto(std::size_t c, const unsigned char* src, std::size_t stride, std::size_t begin,
                              std::size_t m, bool swap) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed Vector3f expected");
  // No points: the arrays may be empty (data() == nullptr), and null + offset is undefined
  // behaviour even when nothing is written (found by fuzz_ply: a PLY with "element vertex 0").
  if (m == 0) return;
  const Target& t = targets_[c];
  withType(t.type, [&](auto tag) {
    using T = decltype(tag);
    float* xyz = reinterpret_cast<float*>(cloud_.points.data()) + 3 * begin;
    switch (t.kind) {
      case Kind::kX: gatherTyped<T>(src, stride, m, xyz + 0, 3, swap); break;
      case Kind::kY: gatherTyped<T>(src, stride, m, xyz + 1, 3, swap); break;
      case Kind::kZ: gatherTyped<T>(src, stride, m, xyz + 2, 3, swap); break;
      case Kind::kIntensity: gatherTyped<T>(src, stride, m, cloud_.intensity.data() + begin, 1, swap); break;
      case Kind::kField:
        gatherTyped<T>(src, stride, m, cloud_.fields[t.field].values.data() + begin, 1, swap);
        break;
      case Kind::kSkip: break;
    }
  });
}

void CloudBuilder::grow(std::size_t n) {
  // Vector3f's default constructor leaves it uninitialised: only the other arrays are zeroed first.
  cloud_.points.resize(n);
  if (intensity_) cloud_.intensity.resize(n);
  for (PointField& f : cloud_.fields) f.values.resize(n);
}

void CloudBuilder::fillPacked(const unsigned char* src, std::size_t stride, const std::vector<std::size_t>& offsets,
                              std::size_t begin, std::size_t m) {
  for (std::size_t c = 0; c < targets_.size(); ++c)
    if (targets_[c].kind != Kind::kSkip) gatherInto(c, src + offsets[c], stride, begin, m, false);
}

double loadScalar(FieldType t, const unsigned char* p, bool swap) {
  double v = 0.0;
  withType(t, [&](auto tag) { v = static_cast<double>(loadRaw<decltype(tag)>(p, swap)); });
  return v;
}

void storeScalar(FieldType t, double v, unsigned char* p) {
  withType(t, [&](auto tag) {
    const auto x = static_cast<decltype(tag)>(v);
    std::memcpy(p, &x, sizeof(x));
  });
}

bool parseNumber(const char*& p, const char* end, double& v) {
  const char* q = p;
  if (q < end && *q == '+') ++q;
  const auto res = std::from_chars(q, end, v, std::chars_format::general);
  if (res.ec != std::errc() || res.ptr == q) return false;
  if (res.ptr < end && !(*res.ptr == ' ' || *res.ptr == '\t' || *res.ptr == '\r' || *res.ptr == '\n')) return false;
  p = res.ptr;
  return true;
}

void appendNumber(std::string& out, FieldType t, double v) {
  char buf[64];
  std::to_chars_result res{};
  if (t == FieldType::kF32) {
    res = std::to_chars(buf, buf + sizeof(buf), static_cast<float>(v));
  } else if (t == FieldType::kF64) {
    res = std::to_chars(buf, buf + sizeof(buf), v);
  } else if (t == FieldType::kU64) {
    res = std::to_chars(buf, buf + sizeof(buf), static_cast<std::uint64_t>(v));
  } else {
    res = std::to_chars(buf, buf + sizeof(buf), static_cast<std::int64_t>(v));
  }
  out.append(buf, res.ptr);
}

PointCloud finishRead(PointCloud cloud, const std::string& format, std::size_t points_in_file,
                      std::vector<std::string> field_names, PointCloudReadReport* report) {
  std::size_t bad_intensity = 0;  // finite x y z but NaN or infinite intensity: said apart (a count, any order)
  if (cloud.hasIntensity())
    bad_intensity = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 16), std::size_t{0},
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t bad) {
          for (std::size_t i = r.begin(); i != r.end(); ++i)
            bad += cloud.points[i].allFinite() && !std::isfinite(cloud.intensity[i]);
          return bad;
        },
        std::plus<>());
  const std::size_t dropped = cloud.removeNonFinite();
  if (report) {
    report->format = format;
    report->points_in_file = points_in_file;
    report->dropped_non_finite = dropped;
    report->dropped_non_finite_intensity = bad_intensity;
    report->field_names = std::move(field_names);
  }
  return cloud;
}

void checkFieldValuesFit(const fs::path& file, const PointCloud& cloud) {
  for (const PointField& f : cloud.fields) {
    if (!fieldTypeIsInteger(f.type)) continue;
    for (std::size_t i = 0; i < f.values.size(); ++i)
      if (!fieldValueFits(f.type, f.values[i]))
        throw Error(file, "field '" + f.name + "' point " + std::to_string(i) + ": value " +
                              std::to_string(f.values[i]) + " does not fit " + fieldTypeName(f.type));
  }
}

}  // namespace mfcalib::detail
