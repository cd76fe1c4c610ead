// The columns the PCD and PLY writers put in a file, checked once, then packed column by column.
#include <set>

#include "mfcalib/core/error.hpp"
#include "point_cloud/internal.hpp"

namespace mfcalib::detail {

namespace {

template <class T, class In>
void scatterTyped(const In* src, std::size_t src_stride, std::size_t n, unsigned char* dst, std::size_t dst_stride) {
  for (std::size_t k = 0; k < n; ++k) {
    const T v = static_cast<T>(src[k * src_stride]);
    std::memcpy(dst + k * dst_stride, &v, sizeof(T));
  }
}

template <class In>
void scatterAs(FieldType t, const In* src, std::size_t src_stride, std::size_t n, unsigned char* dst,
               std::size_t dst_stride) {
  switch (t) {
    case FieldType::kU8: scatterTyped<std::uint8_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kU16: scatterTyped<std::uint16_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kU32: scatterTyped<std::uint32_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kU64: scatterTyped<std::uint64_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kI8: scatterTyped<std::int8_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kI16: scatterTyped<std::int16_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kI32: scatterTyped<std::int32_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kI64: scatterTyped<std::int64_t>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kF32: scatterTyped<float>(src, src_stride, n, dst, dst_stride); break;
    case FieldType::kF64: scatterTyped<double>(src, src_stride, n, dst, dst_stride); break;
  }
}

bool isSingleWord(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (ch <= ' ' || ch >= 127) return false;
  return true;
}

}  // namespace

std::vector<OutColumn> outputColumns(const fs::path& file, const PointCloud& cloud) {
  try {
    cloud.checkConsistent();
  } catch (const Error& e) {
    throw Error(file, std::string("cannot write: ") + e.what());
  }
  checkFieldValuesFit(file, cloud);
  std::vector<OutColumn> cols;
  const float* xyz = reinterpret_cast<const float*>(cloud.points.data());
  for (int axis = 0; axis < 3; ++axis) {
    OutColumn c;
    c.name = std::string(1, static_cast<char>('x' + axis));
    c.f = xyz + axis;
    c.stride = 3;
    cols.push_back(c);
  }
  if (cloud.hasIntensity()) {
    OutColumn c;
    c.name = "intensity";
    c.f = cloud.intensity.data();
    cols.push_back(c);
  }
  std::set<std::string> names;
  for (const OutColumn& c : cols) names.insert(c.name);
  for (const PointField& f : cloud.fields) {
    if (!isSingleWord(f.name)) throw Error(file, "cannot write field '" + f.name + "': names must be one word");
    if (!names.insert(f.name).second)
      throw Error(file, "cannot write field '" + f.name + "': the name is taken by x, y, z or intensity");
    OutColumn c;
    c.name = f.name;
    c.type = f.type;
    c.d = f.values.data();
    cols.push_back(c);
  }
  return cols;
}

void scatterColumn(const OutColumn& c, std::size_t begin, std::size_t n, unsigned char* dst, std::size_t dst_stride) {
  if (c.f) scatterAs(c.type, c.f + begin * c.stride, c.stride, n, dst, dst_stride);
  else if (c.d) scatterAs(c.type, c.d + begin * c.stride, c.stride, n, dst, dst_stride);
  else if (c.u8) scatterAs(c.type, c.u8 + begin * c.stride, c.stride, n, dst, dst_stride);
}

void appendValue(std::string& out, const OutColumn& c, std::size_t i) {
  if (c.f) appendNumber(out, c.type, c.f[i * c.stride]);
  else if (c.d) appendNumber(out, c.type, c.d[i * c.stride]);
  else if (c.u8) appendNumber(out, c.type, c.u8[i * c.stride]);
}

}  // namespace mfcalib::detail
