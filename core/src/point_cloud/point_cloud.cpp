#include "mfcalib/core/point_cloud.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "mfcalib/core/error.hpp"

namespace mfcalib {

std::string fieldTypeName(FieldType t) {
  switch (t) {
    case FieldType::kU8: return "uint8";
    case FieldType::kU16: return "uint16";
    case FieldType::kU32: return "uint32";
    case FieldType::kU64: return "uint64";
    case FieldType::kI8: return "int8";
    case FieldType::kI16: return "int16";
    case FieldType::kI32: return "int32";
    case FieldType::kI64: return "int64";
    case FieldType::kF32: return "float32";
    case FieldType::kF64: return "float64";
  }
  return "unknown";
}

int fieldTypeSize(FieldType t) {
  switch (t) {
    case FieldType::kU8:
    case FieldType::kI8: return 1;
    case FieldType::kU16:
    case FieldType::kI16: return 2;
    case FieldType::kU32:
    case FieldType::kI32:
    case FieldType::kF32: return 4;
    case FieldType::kU64:
    case FieldType::kI64:
    case FieldType::kF64: return 8;
  }
  return 0;
}

bool fieldTypeIsInteger(FieldType t) { return t != FieldType::kF32 && t != FieldType::kF64; }

bool fieldValueFits(FieldType t, double v) {
  if (!fieldTypeIsInteger(t)) return true;
  if (!std::isfinite(v) || v != std::floor(v)) return false;
  switch (t) {
    case FieldType::kU8: return v >= 0 && v <= 255;
    case FieldType::kU16: return v >= 0 && v <= 65535;
    case FieldType::kU32: return v >= 0 && v <= 4294967295.0;
    case FieldType::kU64: return v >= 0 && v < 18446744073709551616.0;
    case FieldType::kI8: return v >= -128 && v <= 127;
    case FieldType::kI16: return v >= -32768 && v <= 32767;
    case FieldType::kI32: return v >= -2147483648.0 && v <= 2147483647.0;
    case FieldType::kI64: return v >= -9223372036854775808.0 && v < 9223372036854775808.0;
    default: return true;
  }
}

const PointField* PointCloud::field(const std::string& name) const {
  for (const PointField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

PointField* PointCloud::field(const std::string& name) {
  for (PointField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

PointField& PointCloud::addField(const std::string& name, FieldType type, double fill) {
  if (PointField* existing = field(name)) return *existing;
  if (name.empty()) throw Error("point cloud: a field needs a name");
  PointField f;
  f.name = name;
  f.type = type;
  f.values.assign(points.size(), fill);
  fields.push_back(std::move(f));
  return fields.back();
}

void PointCloud::reserve(std::size_t n) {
  points.reserve(n);
  intensity.reserve(n);
  for (PointField& f : fields) f.values.reserve(n);
}

PointCloud PointCloud::select(const std::vector<std::size_t>& indices) const {
  const std::size_t n = size();
  for (std::size_t i : indices)
    if (i >= n)
      throw Error("point cloud: select index " + std::to_string(i) + " out of range (" +
                  std::to_string(n) + " points)");
  PointCloud out;
  out.points.resize(indices.size());
  for (std::size_t k = 0; k < indices.size(); ++k) out.points[k] = points[indices[k]];
  if (hasIntensity()) {
    out.intensity.resize(indices.size());
    for (std::size_t k = 0; k < indices.size(); ++k) out.intensity[k] = intensity[indices[k]];
  }
  out.fields.reserve(fields.size());
  for (const PointField& f : fields) {
    PointField g;
    g.name = f.name;
    g.type = f.type;
    g.values.resize(indices.size());
    for (std::size_t k = 0; k < indices.size(); ++k) g.values[k] = f.values[indices[k]];
    out.fields.push_back(std::move(g));
  }
  return out;
}

void PointCloud::append(const PointCloud& other) {
  // An empty cloud without any layout takes the layout of the first cloud appended to it.
  if (empty() && fields.empty() && !hasIntensity()) {
    *this = other;
    return;
  }
  if (other.empty()) return;
  if (!empty() && hasIntensity() != other.hasIntensity())
    throw Error("point cloud: cannot append, only one of the clouds has intensity");
  if (fields.size() != other.fields.size())
    throw Error("point cloud: cannot append, the clouds have different fields");
  std::vector<const PointField*> source;
  for (const PointField& f : fields) {
    const PointField* g = other.field(f.name);
    if (!g) throw Error("point cloud: cannot append, the other cloud has no field '" + f.name + "'");
    source.push_back(g);
  }
  points.insert(points.end(), other.points.begin(), other.points.end());
  intensity.insert(intensity.end(), other.intensity.begin(), other.intensity.end());
  for (std::size_t k = 0; k < fields.size(); ++k)
    fields[k].values.insert(fields[k].values.end(), source[k]->values.begin(), source[k]->values.end());
}

std::size_t PointCloud::removeNonFinite() {
  checkConsistent();
  const std::size_t n = size();
  const bool with_intensity = hasIntensity();
  // The first point to drop, found in parallel (the least index: the same whatever the thread
  // count); a cloud without any, the usual case, is then left as it is, and one with some is
  // compacted from there on, in order.
  auto ok = [&](std::size_t i) { return points[i].allFinite() && (!with_intensity || std::isfinite(intensity[i])); };
  const std::size_t first_bad = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 16), n,
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t first) {
        for (std::size_t i = r.begin(); i != r.end() && i < first; ++i)
          if (!ok(i)) return i;
        return first;
      },
      [](std::size_t a, std::size_t b) { return std::min(a, b); });
  if (first_bad == n) return 0;
  std::size_t kept = first_bad;
  for (std::size_t i = first_bad; i < n; ++i) {
    if (!ok(i)) continue;
    if (kept != i) {
      points[kept] = points[i];
      if (with_intensity) intensity[kept] = intensity[i];
      for (PointField& f : fields) f.values[kept] = f.values[i];
    }
    ++kept;
  }
  points.resize(kept);
  if (with_intensity) intensity.resize(kept);
  for (PointField& f : fields) f.values.resize(kept);
  return n - kept;
}

void PointCloud::checkConsistent() const {
  const std::size_t n = size();
  if (hasIntensity() && intensity.size() != n)
    throw Error("point cloud: " + std::to_string(intensity.size()) + " intensities for " +
                std::to_string(n) + " points");
  std::set<std::string> names;
  for (const PointField& f : fields) {
    if (f.name.empty()) throw Error("point cloud: a field has no name");
    if (!names.insert(f.name).second) throw Error("point cloud: field '" + f.name + "' appears twice");
    if (f.values.size() != n)
      throw Error("point cloud: field '" + f.name + "' has " + std::to_string(f.values.size()) +
                  " values for " + std::to_string(n) + " points");
  }
}

}  // namespace mfcalib
